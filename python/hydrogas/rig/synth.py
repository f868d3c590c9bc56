"""Rig records made to order: a clean run (any model's, sampled finely) given a
rig's imperfections, so that the tools can be checked against a known truth.

The channels are sampled at the rig's ``rate`` from the clean run by cubic
interpolation; the displacement channel reads ``displacement_scale`` long and
carries white ``displacement_noise`` (m, RMS); the force channel is ``lag``
late (its sample at ``t`` holds the force at ``t - lag``) and carries white
noise of ``force_noise`` times the force's peak-to-peak; the clock starts at
``clock``.
"""

from __future__ import annotations

import numpy as np

from .read import RigRecord


def rig_record(time, displacement, force, *, rate: float = 512.0, displacement_noise: float = 0.0,
               force_noise: float = 0.0, displacement_scale: float = 1.0, lag: float = 0.0, clock: float = 0.0,
               seed: int = 0, source: str = "synthetic") -> RigRecord:
    """A `RigRecord` as a rig would write the clean run ``time, displacement, force`` (SI, product signs)."""
    from scipy.interpolate import CubicSpline

    t = np.asarray(time, dtype=float)
    start = t[0] + max(lag, 0.0)
    n = int(np.floor((t[-1] - start) * rate + 1e-9)) + 1
    ts = start + np.arange(n) / rate
    s = CubicSpline(t, np.asarray(displacement, dtype=float))(ts)
    f = CubicSpline(t, np.asarray(force, dtype=float))(ts - lag)
    rng = np.random.default_rng(seed)
    s_noise = rng.normal(0.0, displacement_noise, n) if displacement_noise > 0 else 0.0
    f_noise = rng.normal(0.0, force_noise * float(np.ptp(f)), n) if force_noise > 0 else 0.0
    return RigRecord(ts - start + clock, displacement_scale * s + s_noise, f + f_noise, source)


__all__ = ["rig_record"]
