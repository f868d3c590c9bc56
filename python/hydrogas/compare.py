"""A unit against a rig record: the model driven by exactly the motion the rig
measured, compared over the record's steady cycles (the paper's Figs. 20-22)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
import numpy as np

from .errors import HydrogasError
from .experiment import Tabulated
from .parameters import Unit
from .rigdata import RigRecord
from .simulation import SimulationResult, SolverSettings, simulate


def dominant_frequency(record: RigRecord) -> float:
    """The displacement's fundamental frequency (Hz), from the peak of its spectrum
    refined by parabolic interpolation (evenly resampled first)."""
    t = np.linspace(record.time[0], record.time[-1], max(len(record.time), 256))
    s = np.interp(t, record.time, record.displacement)
    s = s - s.mean()
    spectrum = np.abs(np.fft.rfft(s * np.hanning(len(s))))
    k = int(np.argmax(spectrum[1:])) + 1
    if 1 <= k < len(spectrum) - 1:
        a, b, c = spectrum[k - 1 : k + 2]
        k = k + 0.5 * (a - c) / (a - 2 * b + c)
    return float(k / (t[-1] - t[0]) * (len(s) - 1) / len(s))


def steady_window(record: RigRecord, frequency: float | None = None, skip_cycles: float = 1.0) -> tuple[float, float, int]:
    """``(t_start, t_end, cycles)``: the whole cycles at the record's end after
    ``skip_cycles`` of start-up transient."""
    f = frequency or dominant_frequency(record)
    period = 1.0 / f
    duration = record.time[-1] - record.time[0]
    # A record of whole cycles, its period estimated a hair long, must still count them all.
    cycles = int(math.floor(duration / period - skip_cycles + 0.01))
    if cycles < 1:
        raise HydrogasError(f"{record.source}: {duration:.3g} s holds no whole cycle of {f:.3g} Hz after {skip_cycles:g} start-up cycle(s)")
    return record.time[-1] - cycles * period, record.time[-1], cycles


@dataclass(frozen=True)
class Comparison:
    """The measured and simulated force of one record over its steady cycles, and their errors."""

    record: RigRecord
    simulated: SimulationResult
    frequency: float
    window: tuple[float, float]
    cycles: int
    metrics: dict

    @property
    def steady(self) -> np.ndarray:
        return (self.record.time >= self.window[0] - 1e-12) & (self.record.time <= self.window[1] + 1e-12)


def _energy(t, s, f, cycles: int) -> float:
    """Work done on the unit per cycle, ``oint F ds``, over the whole cycles."""
    return float(np.trapezoid(f, s) / cycles)


def compare(unit: Unit, record: RigRecord, *, frequency: float | None = None, skip_cycles: float = 1.0,
            solver: SolverSettings | None = None) -> Comparison:
    """Simulates ``unit`` under the record's own displacement and compares the forces
    over its steady cycles: normalised RMS force error (of the measured peak-to-peak),
    peak force errors in rebound and compression, and the energy per cycle."""
    f = frequency or dominant_frequency(record)
    t0, t1, cycles = steady_window(record, f, skip_cycles)
    sim = simulate(unit, Tabulated(record.time, record.displacement, name=Path(record.source).name or "record"),
                   times=record.time, solver=solver)
    steady = (record.time >= t0 - 1e-12) & (record.time <= t1 + 1e-12)
    fm, fs = record.force[steady], sim.force[steady]
    span = float(np.ptp(fm)) or 1.0
    metrics = {
        "frequency": f,
        "steady_cycles": cycles,
        "nrms_force_error": float(np.sqrt(np.mean((fs - fm) ** 2)) / span),
        "peak_force_error_rebound": float(fs.max() - fm.max()),
        "peak_force_error_compression": float(fs.min() - fm.min()),
        "energy_per_cycle_measured": _energy(record.time[steady], record.displacement[steady], fm, cycles),
        "energy_per_cycle_simulated": _energy(record.time[steady], record.displacement[steady], fs, cycles),
        "valid": sim.valid,
        "invalid_quantity": sim.invalid["quantity"] if sim.invalid else "",
        "invalid_time": sim.invalid["time"] if sim.invalid else math.nan,
    }
    return Comparison(record, sim, f, (t0, t1), cycles, metrics)


def plot_comparison(c: Comparison):
    """Measured and simulated force against time, displacement and velocity (the paper's Figs. 20-22)."""
    from .plotting import _pyplot

    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    m = c.steady
    x_axes = [
        (c.record.time[m], "time [s]"),
        (c.record.displacement[m] * 1e3, "displacement [mm] (extension +)"),
        (c.simulated.velocity[m], "velocity [m/s] (extension +)"),
    ]
    for ax, (x, label) in zip(axes, x_axes):
        ax.plot(x, c.record.force[m] / 1e3, ".", ms=2, color="0.35", label="measured")
        ax.plot(x, c.simulated.force[m] / 1e3, lw=1.3, label="simulated")
        ax.set_xlabel(label)
        ax.set_ylabel("force [kN] (tension +)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{Path(c.record.source).name}: {c.frequency:.3g} Hz, last {c.cycles} cycle(s); "
                 f"NRMS error {100 * c.metrics['nrms_force_error']:.2f} % of the measured range")
    return fig
