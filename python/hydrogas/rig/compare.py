"""A unit against a rig record: the model driven by an estimate of the motion
the rig made (`hydrogas.rig.motion`), its force lined up with the force channel
(`hydrogas.rig.lag`), compared over the record's steady cycles (the paper's
Figs. 20-22) or, for a record that is not a steady sine, over its whole length
or a window the user gives."""

from __future__ import annotations

import math
import warnings as _warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import HydrogasError, ParameterError
from ..experiment import Tabulated
from ..parameters import Unit
from ..simulation import SimulationResult, SolverSettings, simulate
from .lag import estimate_lag, shifted_motion
from .motion import MotionEstimate, estimate_motion, harmonic_estimate, is_periodic, spectral_peak
from .read import RigRecord
from ..validity import reason

#: At most this many points a trace is drawn with (the data stays whole).
MAX_DRAWN = 4000


def dominant_frequency(record: RigRecord) -> float:
    """The displacement's fundamental frequency (Hz), from the peak of its spectrum
    refined by parabolic interpolation (evenly resampled first)."""
    return spectral_peak(record.time, record.displacement)


def check_skip_cycles(skip_cycles) -> float:
    """``skip_cycles`` as a number of start-up cycles: finite and not negative."""
    try:
        value = float(skip_cycles)
    except (TypeError, ValueError):
        raise ParameterError(f"skip_cycles: expected a number of cycles, got {skip_cycles!r}", "skip_cycles") from None
    if not math.isfinite(value) or value < 0:
        raise ParameterError(f"skip_cycles: must be a finite number of at least 0, got {skip_cycles!r}", "skip_cycles")
    return value


def check_window(record: RigRecord, window) -> tuple[float, float] | None:
    """A user window ``(t_start, t_end)`` (s, the record's clock) inside the record, or None."""
    if window is None:
        return None
    try:
        t0, t1 = (float(x) for x in window)
    except (TypeError, ValueError):
        raise ParameterError(f"window: expected (start, end) in seconds, got {window!r}", "window") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
        raise ParameterError(f"window: the start must come before the end, got {t0:g} s to {t1:g} s", "window")
    a, b = float(record.time[0]), float(record.time[-1])
    if t0 < a - 1e-9 or t1 > b + 1e-9:
        raise ParameterError(f"{record.source}: the window {t0:g} s to {t1:g} s leaves the record ({a:g} s to {b:g} s)", "window")
    if np.count_nonzero((record.time >= t0) & (record.time <= t1)) < 8:
        raise ParameterError(f"{record.source}: the window {t0:g} s to {t1:g} s holds fewer than 8 samples", "window")
    return t0, t1


def steady_window(record: RigRecord, frequency: float | None = None, skip_cycles: float = 1.0) -> tuple[float, float, int]:
    """``(t_start, t_end, cycles)``: the whole cycles at the record's end after
    ``skip_cycles`` of start-up transient."""
    skip_cycles = check_skip_cycles(skip_cycles)
    f = frequency or dominant_frequency(record)
    period = 1.0 / f
    duration = record.time[-1] - record.time[0]
    # A record of whole cycles, its period estimated a hair long, must still count them all.
    cycles = int(math.floor(duration / period - skip_cycles + 0.01))
    if cycles < 1:
        raise HydrogasError(f"{record.source}: {duration:.3g} s holds no whole cycle of {f:.3g} Hz after {skip_cycles:g} start-up cycle(s)")
    return record.time[-1] - cycles * period, record.time[-1], cycles


@dataclass(frozen=True)
class Plan:
    """How one record is compared: the motion estimate, the window and its cycles
    (0 for a record that is not periodic), decided before anything is simulated."""

    record: RigRecord
    motion: MotionEstimate
    window: tuple[float, float]
    cycles: int
    #: The fundamental of a periodic record (Hz), None for any other.
    frequency: float | None = None

    @property
    def periodic(self) -> bool:
        return self.frequency is not None

    @property
    def mask(self) -> np.ndarray:
        t = self.record.time
        return (t >= self.window[0] - 1e-12) & (t <= self.window[1] + 1e-12)

    def blocks(self) -> np.ndarray:
        """A block number per sample of the window: its cycle for a periodic
        record, else stretches of a second (the bootstrap's blocks)."""
        t = self.record.time[self.mask] - self.window[0]
        length = 1.0 / self.frequency if self.periodic else 1.0
        count = max(self.cycles, 1) if self.periodic else max(1, int(round((self.window[1] - self.window[0]) / length)))
        return np.minimum((t / length).astype(int), count - 1)


def plan_record(record: RigRecord, *, motion: "str | MotionEstimate" = "auto", skip_cycles: float = 1.0,
                window=None, frequency: float | None = None) -> Plan:
    """The motion estimate and the window of ``record`` (see `compare`)."""
    skip_cycles = check_skip_cycles(skip_cycles)
    user = check_window(record, window)
    if isinstance(motion, MotionEstimate):
        est = motion
    else:
        try:
            est = estimate_motion(record.time, record.displacement, motion, frequency)
        except HydrogasError as exc:
            raise HydrogasError(f"{record.source}: {exc}") from None
    f = est.frequency
    if est.kind != "harmonic" and motion != "auto":
        # Raw or smoothed samples of a periodic record keep its steady cycles.
        periodic = harmonic_estimate(record.time, record.displacement, frequency)
        f = periodic.frequency if is_periodic(record.time, record.displacement, periodic) else None
    if f:
        if user:
            return Plan(record, est, user, max(1, int(math.floor((user[1] - user[0]) * f + 0.01))), f)
        t0, t1, cycles = steady_window(record, f, skip_cycles)
        return Plan(record, est, (t0, t1), cycles, f)
    if user:
        return Plan(record, est, user, 0)
    return Plan(record, est, (float(record.time[0]), float(record.time[-1])), 0)


def drive(unit: Unit, plan: Plan, lag: float = 0.0, displacement_scale: float = 1.0,
          solver: SolverSettings | None = None) -> SimulationResult:
    """The model under the plan's motion estimate, its force lined up with a
    force channel ``lag`` late, the displacement read ``displacement_scale`` long."""
    r = plan.record
    motion = shifted_motion(plan.motion, r.time, lag, displacement_scale)
    return simulate(unit, Tabulated(r.time, motion, name=Path(r.source).name or "record"), times=r.time, solver=solver)


def residual_autocorrelation(residual) -> float:
    """The lag-one autocorrelation of a residual (0 for white noise, near 1 for a smooth misfit)."""
    r = np.asarray(residual, dtype=float)
    r = r - r.mean()
    den = float(np.dot(r, r))
    return float(np.dot(r[:-1], r[1:]) / den) if den > 0 and len(r) > 2 else 0.0


@dataclass(frozen=True)
class Comparison:
    """The measured and simulated force of one record over its window, and their errors."""

    record: RigRecord
    simulated: SimulationResult
    frequency: float | None
    window: tuple[float, float]
    cycles: int
    metrics: dict
    motion: MotionEstimate | None = None
    lag: float = 0.0
    displacement_scale: float = 1.0
    warnings: list = field(default_factory=list)

    @property
    def steady(self) -> np.ndarray:
        return (self.record.time >= self.window[0] - 1e-12) & (self.record.time <= self.window[1] + 1e-12)

    @property
    def periodic(self) -> bool:
        return self.cycles > 0 and self.frequency is not None

    def driven_displacement(self) -> np.ndarray:
        """The motion the model was driven with, at the record's times."""
        if self.motion is None:
            return self.record.displacement
        return shifted_motion(self.motion, self.record.time, self.lag, self.displacement_scale)

    def driven_velocity(self) -> np.ndarray:
        if self.motion is None:
            return self.simulated.velocity
        return self.motion.velocity_at(self.record.time - self.lag) / self.displacement_scale


def compare(unit: Unit, record: RigRecord, *, frequency: float | None = None, skip_cycles: float = 1.0,
            solver: SolverSettings | None = None, motion: "str | MotionEstimate" = "auto", window=None,
            lag: "float | str" = 0.0, displacement_scale: float = 1.0) -> Comparison:
    """Simulates ``unit`` under an estimate of the record's motion and compares the forces.

    ``motion``: "auto" (a harmonic fit for a periodic record, else a smoothing
    spline), "harmonic", "smooth" or "raw" (see `hydrogas.rig.motion`).
    ``window``: ``(t_start, t_end)`` in the record's clock; by default a
    periodic record's whole cycles after ``skip_cycles`` start-up cycles, any
    other record's whole length. ``lag``: the force channel's delay behind the
    displacement channel (s), or "auto" to estimate it against this unit and
    remove it; the estimate is reported either way. ``displacement_scale``: how
    long the displacement channel reads (a fit's sensor scale).

    Metrics: the normalised RMS force error (of the measured peak-to-peak),
    the peak force errors in rebound and compression, the energy over the
    window measured and simulated (and per cycle for a periodic record), the
    residual's lag-one autocorrelation, the motion estimate and the lag.
    """
    if not (isinstance(lag, str) and lag == "auto"):
        try:
            lag = float(lag)
        except (TypeError, ValueError):
            raise ParameterError(f"lag: expected seconds or 'auto', got {lag!r}", "lag") from None
        if not math.isfinite(lag) or abs(lag) > 1.0:
            raise ParameterError(f"lag: must be a finite delay under 1 s, got {lag!r}", "lag")
    if not (math.isfinite(displacement_scale) and 0.5 < displacement_scale < 2.0):
        raise ParameterError(f"displacement_scale: must lie between 0.5 and 2, got {displacement_scale!r}")
    plan = plan_record(record, motion=motion, skip_cycles=skip_cycles, window=window, frequency=frequency)
    sim = drive(unit, plan, 0.0 if lag == "auto" else lag, displacement_scale, solver)
    mask = plan.mask
    found = estimate_lag(record.time, record.force, sim.force, mask) + (0.0 if lag == "auto" else lag)
    if lag == "auto":
        lag = found
        sim = drive(unit, plan, lag, displacement_scale, solver)
        found = lag + estimate_lag(record.time, record.force, sim.force, mask)
    return _comparison(plan, sim, lag, displacement_scale, found)


def _integral(t, y, a: float, b: float) -> float:
    """The trapezoidal integral of samples ``y`` at ``t`` over exactly ``[a, b]``
    (the end pieces interpolated): whole cycles stay whole between samples."""
    inside = (t > a) & (t < b)
    ts = np.concatenate([[a], t[inside], [b]])
    ys = np.concatenate([[np.interp(a, t, y)], y[inside], [np.interp(b, t, y)]])
    return float(np.trapezoid(ys, ts))


def _comparison(plan: Plan, sim: SimulationResult, lag: float, scale: float, found: float) -> Comparison:
    record, mask, cycles = plan.record, plan.mask, plan.cycles
    fm, fs = record.force[mask], sim.force[mask]
    span = float(np.ptp(fm)) or 1.0
    v = plan.motion.velocity_at(record.time - lag) / scale
    e_meas = _integral(record.time, record.force * v, *plan.window)
    e_sim = _integral(record.time, sim.force * v, *plan.window)
    periodic = plan.periodic and cycles > 0
    per = (lambda e: e / cycles) if periodic else (lambda e: math.nan)
    metrics = {
        "motion": plan.motion.kind,
        "motion_noise": plan.motion.noise,
        "harmonics": plan.motion.harmonics,
        "frequency": plan.frequency if plan.frequency else math.nan,
        "steady_cycles": cycles,
        "window_start": plan.window[0],
        "window_end": plan.window[1],
        "lag": lag,
        "lag_estimated": found,
        "displacement_scale": scale,
        "nrms_force_error": float(np.sqrt(np.mean((fs - fm) ** 2)) / span),
        "peak_force_error_rebound": float(fs.max() - fm.max()),
        "peak_force_error_compression": float(fs.min() - fm.min()),
        "energy_measured": e_meas,
        "energy_simulated": e_sim,
        "energy_per_cycle_measured": per(e_meas),
        "energy_per_cycle_simulated": per(e_sim),
        "residual_autocorrelation": residual_autocorrelation(fs - fm),
        "valid": sim.valid,
        "invalid_quantity": sim.invalid["quantity"] if sim.invalid else "",
        "invalid_time": sim.invalid["time"] if sim.invalid else math.nan,
        "invalid_reason": reason(sim.invalid) or "",
    }
    notes = []
    if e_meas < 0 and abs(e_meas) > 0.05 * abs(e_sim):
        per_what = f"{e_meas / cycles:.4g} J per cycle" if periodic else f"{e_meas:.4g} J over the window"
        notes.append(f"{record.source}: the measured force dissipates {per_what}, a negative energy that a passive "
                     "unit cannot have: the force's sign is likely flipped (try --convention compression-positive, "
                     "or convention= in Python)")
        _warnings.warn(notes[-1], UserWarning, stacklevel=3)
    if not sim.valid:
        # simulate() has said so already, naming the record.
        notes.append(f"{record.source}: the simulation left the model's validity ({reason(sim.invalid)}); "
                     "its comparison is not to be trusted")
    return Comparison(record, sim, plan.frequency, plan.window, cycles, metrics, plan.motion, lag, scale, notes)


def _every(n: int, limit: int = MAX_DRAWN) -> slice:
    return slice(None, None, max(1, int(math.ceil(n / limit))))


def plot_comparison(c: Comparison, title: str | None = None, before: Comparison | None = None):
    """Measured and simulated force against time, displacement and velocity (the
    paper's Figs. 20-22), with ``before`` (a fit's starting unit) dashed; at most
    `MAX_DRAWN` points a trace are drawn."""
    from ..plotting import _pyplot

    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    m = np.nonzero(c.steady)[0]
    m = m[_every(len(m))]
    s, v = c.driven_displacement(), c.driven_velocity()
    x_axes = [
        (c.record.time[m], "time [s]"),
        (s[m] * 1e3, "displacement [mm] (extension +, as driven)"),
        (v[m], "velocity [m/s] (extension +)"),
    ]
    for ax, (x, label) in zip(axes, x_axes):
        ax.plot(x, c.record.force[m] / 1e3, ".", ms=2, color="0.35", label="measured", rasterized=True)
        if before is not None:
            ax.plot(x, before.simulated.force[m] / 1e3, lw=1.0, ls="--", color="tab:orange",
                    label=f"before fit ({100 * before.metrics['nrms_force_error']:.2f} %)")
        ax.plot(x, c.simulated.force[m] / 1e3, lw=1.3, color="tab:blue",
                label="after fit" if before is not None else "simulated")
        ax.set_xlabel(label)
        ax.set_ylabel("force [kN] (tension +)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    span = f"{c.frequency:.3g} Hz, last {c.cycles} cycle(s)" if c.periodic else \
        f"{c.window[0]:.3g} s to {c.window[1]:.3g} s"
    fig.suptitle(title or f"{Path(c.record.source).name}: {span}; "
                 f"NRMS error {100 * c.metrics['nrms_force_error']:.2f} % of the measured range")
    return fig


__all__ = ["Comparison", "MAX_DRAWN", "Plan", "check_skip_cycles", "check_window", "compare", "dominant_frequency",
           "drive", "plan_record", "plot_comparison", "residual_autocorrelation", "steady_window"]
