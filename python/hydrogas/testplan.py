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
from .memory import check_memory
from .simulation import SimulationResult, SolverSettings, run_bytes, simulate_batch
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
    #: How many last cycles of each point the result keeps (None: every cycle).
    #: The outputs need the last one; a long plan holds only that.
    keep_cycles: int | None = 1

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
    ``results`` the runs that completed; ``static`` the unit's static curve over
    the plan's travel; ``failures`` the points whose solve failed, with the error
    (their rows in ``summary`` are invalid, ``invalid_quantity`` "solver", and
    ``invalid_reason`` says why).
    """

    unit: Unit
    plan: TestPlan
    results: list[SimulationResult]
    summary: "object"
    static: StaticCurve
    failures: list = field(default_factory=list)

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
        if not frames:  # every point failed
            return pd.DataFrame(columns=["point", "frequency", "amplitude", *self.unit_columns()])
        return pd.concat(frames, ignore_index=True)

    def unit_columns(self) -> tuple[str, ...]:
        from .simulation import COLUMNS, GAS_TEMPERATURE

        return COLUMNS + ((GAS_TEMPERATURE,) if self.unit.gas != "polytropic" else ())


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
    kept = plan.cycles if plan.keep_cycles is None else min(plan.keep_cycles, plan.cycles)
    check_memory(run_bytes(plan.cycles, plan.points_per_cycle, kept, len(points), min(chunk, len(points))), "the test plan")
    runs: list = []
    for start in range(0, len(points), chunk):
        sines = [s for _, s in points[start : start + chunk]]
        # A point whose solve fails is a row marked invalid with its reason; the rest complete.
        runs += simulate_batch(unit, sines, plan.cycles, plan.points_per_cycle, solver=solver, errors="return", keep_cycles=plan.keep_cycles)
        if progress:
            progress(len(runs), len(points))
    rows = []
    results: list[SimulationResult] = []
    failures: list[tuple[Sine, Exception]] = []
    for (fi, sine), res in zip(points, runs):
        row = {"frequency_hz": sine.frequency, "amplitude_m": sine.amplitude}
        if plan.roads:
            row["speed_m_s"] = plan.roads[fi].speed
            row["wavelength_m"] = plan.roads[fi].wavelength
        if isinstance(res, BaseException):
            failures.append((sine, res))
            row.update({k: math.nan for k in METRIC_COLUMNS})
            row.update(min_p1_pa=math.nan, min_p2_pa=math.nan, valid=False, invalid_time_s=getattr(res, "time", None) or math.nan,
                       invalid_quantity="solver", invalid_value=math.nan, invalid_reason=f"the solve failed: {res}")
            rows.append(row)
            continue
        results.append(res)
        c = res.last_cycle()
        row.update(cycle_metrics(c.time, c.displacement, c.velocity, c.force, c.damping_force, sine.frequency, sine.amplitude))
        row["min_p1_pa"] = float(res.p1.min())
        row["min_p2_pa"] = float(res.p2.min())
        bad = res.invalid
        row["valid"] = bad is None
        row["invalid_time_s"] = bad["time"] if bad else math.nan
        row["invalid_quantity"] = bad["quantity"] if bad else ""
        row["invalid_value"] = bad["value"] if bad else math.nan
        row["invalid_reason"] = bad["reason"] if bad else ""
        rows.append(row)
    travel = max(plan.amplitudes) or 0.01
    curve = static_curve(unit, np.linspace(-travel, travel, 201))
    return PlanResult(unit, plan, results, pd.DataFrame(rows), curve, failures)


#: The columns `cycle_metrics` gives, NaN in the row of a point whose solve failed.
METRIC_COLUMNS = tuple(cycle_metrics(*(np.array([0.0, 0.25, 0.5, 0.75, 1.0]),) * 5, 1.0, 1.0))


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
