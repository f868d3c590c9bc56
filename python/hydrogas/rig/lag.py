"""The delay between a rig's force and displacement channels.

A rig's conditioning filters skew its channels by a few milliseconds: the force
sample at ``t`` holds the force at ``t - lag``. Against a simulation driven by
the displacement, the lag is the shift of the simulated force that best matches
the measured one: least squares over whole-sample shifts, refined between
samples by a parabola through the three best.

A positive lag: the force channel is late. The model is then driven by the
motion at ``t - lag`` (`shifted_motion`), which puts its force where the
channel recorded it.
"""

from __future__ import annotations

import numpy as np

#: The largest lag searched for (s).
MAX_LAG = 0.05


def estimate_lag(time, measured, simulated, mask=None, max_lag: float = MAX_LAG) -> float:
    """The lag (s) of ``measured`` behind ``simulated`` (both at ``time``), over ``mask``."""
    t = np.asarray(time, dtype=float)
    fm, fs = np.asarray(measured, dtype=float), np.asarray(simulated, dtype=float)
    m = np.ones(len(t), bool) if mask is None else np.asarray(mask, bool)
    dt = float(np.median(np.diff(t)))
    n = max(1, int(min(max_lag, 0.25 * (t[-1] - t[0])) / dt))
    shifts = np.arange(-n, n + 1)
    idx = np.nonzero(m)[0]
    idx = idx[(idx >= n) & (idx < len(t) - n)]
    if idx.size < 8:
        return 0.0
    # measured(t) = simulated(t - lag): lag = k samples pairs measured[i] with simulated[i - k].
    cost = np.array([np.mean((fm[idx] - fs[idx - k]) ** 2) for k in shifts])
    j = int(np.argmin(cost))
    best = float(shifts[j])
    if 0 < j < len(shifts) - 1:
        a, b, c = cost[j - 1 : j + 2]
        den = a - 2 * b + c
        if den > 0:
            best += 0.5 * (a - c) / den
    return best * dt


def shifted_motion(estimate, time, lag: float, scale: float = 1.0) -> np.ndarray:
    """The motion the model is driven with so that its force lines up with a force
    channel ``lag`` late: the estimate at ``t - lag``, over the sensor's ``scale``."""
    return estimate.at(np.asarray(time, dtype=float) - lag) / scale


__all__ = ["MAX_LAG", "estimate_lag", "shifted_motion"]
