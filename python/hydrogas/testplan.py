"""The paper's test plan: every point of a frequency x amplitude grid, run in
the core's batch, read off as the paper reads a rig test (docs/physics.md section 5).

>>> import hydrogas as hg
>>> plan = hg.TestPlan(frequencies=[1, 2], amplitudes=[0.01, 0.02])
>>> result = hg.run_test_plan(hg.load_unit("bmr"), plan)
>>> len(result.summary), bool(result.summary["valid"].all())
(4, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .errors import ExcitationError
from .experiment import Sine
from .metrics import cycle_metrics
from .parameters import Unit
from .quantities import to_si
from .simulation import SimulationResult, SolverSettings, simulate_batch
from .static import StaticCurve, static_curve

#: The paper's plan (docs/physics.md section 5): 1-5 Hz x 10-50 mm.
PAPER_FREQUENCIES = (1.0, 2.0, 3.0, 4.0, 5.0)
PAPER_AMPLITUDES = (0.01, 0.02, 0.03, 0.04, 0.05)


def _values(values: Sequence, unit: str, what: str, positive: bool) -> tuple[float, ...]:
    if values is None or len(values) == 0:
        raise ExcitationError(f"{what}: the list is empty")
    out = []
    for raw in values:
        try:
            v = to_si(raw, unit, what)
        except ValueError as exc:
            raise ExcitationError(str(exc)) from None
        if not (v > 0 if positive else v >= 0):
            raise ExcitationError(f"{what}: must be {'positive' if positive else 'zero or positive'}, got {raw!r}")
        out.append(v)
    return tuple(out)


@dataclass(frozen=True)
class RoadPoint:
    """A road that causes a frequency: speed ``v`` (m/s) on a wavelength ``a`` (m), ``f = v / a``."""

    speed: float
    wavelength: float

    @property
    def frequency(self) -> float:
        return self.speed / self.wavelength


@dataclass(frozen=True)
class TestPlan:
    """A grid of sine tests: every frequency (Hz) with every amplitude (m).

    Either give ``frequencies``, or build it from roads with `TestPlan.from_roads`.
    Values may carry units (``"25 mm"``).
    """

    __test__ = False  # not a pytest class

    frequencies: Sequence[float] = PAPER_FREQUENCIES
    amplitudes: Sequence[float] = PAPER_AMPLITUDES
    cycles: int = 5
    points_per_cycle: int = 720
    roads: tuple[RoadPoint, ...] | None = field(default=None)

    def __post_init__(self):
        object.__setattr__(self, "frequencies", _values(self.frequencies, "Hz", "frequencies", True))
        object.__setattr__(self, "amplitudes", _values(self.amplitudes, "m", "amplitudes", False))

    @classmethod
    def from_roads(cls, speeds, wavelengths, amplitudes=PAPER_AMPLITUDES, **kw) -> "TestPlan":
        """Every speed on every wavelength (docs/physics.md section 5: ``f = v / a``), at every amplitude."""
        v = _values(speeds, "m/s", "speeds", True)
        a = _values(wavelengths, "m", "wavelengths", True)
        roads = tuple(RoadPoint(s, w) for s in v for w in a)
        return cls(frequencies=[r.frequency for r in roads], amplitudes=amplitudes, roads=roads, **kw)

    def points(self) -> list[tuple[int, Sine]]:
        """``(frequency index, Sine)`` for every point, frequency-major."""
        return [(i, Sine(f, a)) for i, f in enumerate(self.frequencies) for a in self.amplitudes]


@dataclass
class PlanResult:
    """Every point's last cycle and characteristics.

    ``summary`` is a DataFrame, one row a point (the columns of `cycle_metrics`,
    frequency, amplitude, road speed and wavelength where given, and validity);
    ``results`` the runs; ``static`` the unit's static curve over the plan's travel.
    """

    unit: Unit
    plan: TestPlan
    results: list[SimulationResult]
    summary: "object"
    static: StaticCurve

    @property
    def invalid(self):
        """The rows of ``summary`` outside the model's validity."""
        return self.summary[~self.summary["valid"]]

    def cycles(self):
        """The last cycle of every point in long form: the CSV columns plus frequency and amplitude."""
        import pandas as pd

        frames = []
        for i, r in enumerate(self.results):
            df = r.last_cycle().to_pandas()
            df.insert(0, "amplitude", r.experiment.amplitude)
            df.insert(0, "frequency", r.experiment.frequency)
            df.insert(0, "point", i)
            frames.append(df)
        return pd.concat(frames, ignore_index=True)


def run_test_plan(
    unit: Unit,
    plan: TestPlan | None = None,
    *,
    solver: SolverSettings | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> PlanResult:
    """Runs every point of ``plan`` on ``unit`` in the core's batch (over the cores).

    All points are checked against the stroke before any runs; ``progress(done,
    total)`` is called as chunks of points finish.
    """
    import os

    import pandas as pd

    plan = plan or TestPlan()
    points = plan.points()
    for _, sine in points:
        unit._core.check_sine(sine.frequency, sine.amplitude)
    chunk = max(2 * (os.cpu_count() or 1), 1)
    results: list[SimulationResult] = []
    for start in range(0, len(points), chunk):
        sines = [s for _, s in points[start : start + chunk]]
        results += simulate_batch(unit, sines, plan.cycles, plan.points_per_cycle, solver=solver)
        if progress:
            progress(len(results), len(points))
    rows = []
    for (fi, sine), res in zip(points, results):
        c = res.last_cycle()
        row = {"frequency": sine.frequency, "amplitude": sine.amplitude}
        if plan.roads:
            row["speed"] = plan.roads[fi].speed
            row["wavelength"] = plan.roads[fi].wavelength
        row.update(cycle_metrics(c.time, c.displacement, c.velocity, c.force, c.damping_force, sine.frequency, sine.amplitude))
        row["min_p1"] = float(res.p1.min())
        row["min_p2"] = float(res.p2.min())
        bad = res.invalid
        row["valid"] = bad is None
        row["invalid_time"] = bad["time"] if bad else math.nan
        row["invalid_quantity"] = bad["quantity"] if bad else ""
        row["invalid_value"] = bad["value"] if bad else math.nan
        rows.append(row)
    travel = max(plan.amplitudes) or 0.01
    curve = static_curve(unit, np.linspace(-travel, travel, 201))
    return PlanResult(unit, plan, results, pd.DataFrame(rows), curve)


def linear_spring(curve: StaticCurve) -> tuple[np.ndarray, np.ndarray]:
    """A linear spring (a torsion bar) with the static curve's load and rate at
    mid-stroke: its force and stored energy at the curve's displacements."""
    s = curve.displacement
    mid = int(np.argmin(np.abs(s)))
    f0, k0 = curve.force[mid] - curve.stiffness[mid] * s[mid], curve.stiffness[mid]
    force = f0 + k0 * s
    # Work done on it from 0 to s: int F_c dZ with F_c = -force, Z = -s.
    energy = -f0 * (-s) + 0.5 * k0 * s**2
    return force, energy


__all__ = ["PAPER_AMPLITUDES", "PAPER_FREQUENCIES", "PlanResult", "RoadPoint", "TestPlan", "linear_spring", "run_test_plan"]
