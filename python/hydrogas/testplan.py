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
from .metrics import AT_REST_NOTE, UNDEFINED_AT_REST, cycle_metrics
from .parameters import Unit
from .quantities import to_si
from .memory import check_memory
from .simulation import SimulationResult, SolverSettings, _batch, check_step_budget, run_bytes
from .validity import warn_points
from .static import StaticCurve, static_curve
from .tables import set_attrs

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

    def label(self) -> str:
        """``"36 km/h on 4 m (2.5 Hz)"``: two roads of one frequency stay apart."""
        return f"{self.speed * 3.6:.4g} km/h on {self.wavelength:.4g} m ({self.frequency:.4g} Hz)"

    def stem(self) -> str:
        """A file-name stem: ``"36kmh_4m"``."""
        return f"{self.speed * 3.6:.4g}kmh_{self.wavelength:.4g}m".replace(".", "p")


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

    def frequency_label(self, i: int) -> str:
        """The ``i``-th frequency as the plan states it: ``"2 Hz"``, or its road ``"36 km/h on 4 m (2.5 Hz)"``."""
        return self.roads[i].label() if self.roads else f"{self.frequencies[i]:g} Hz"

    def groups(self) -> list[tuple[str, str, list[int]]]:
        """``(label, file stem, point indices)`` a distinct frequency of the plan, or
        a distinct road (two roads of one frequency are two groups), in plan order."""
        n = len(self.amplitudes)
        out, seen = [], set()
        for i, f in enumerate(self.frequencies):
            key = (self.roads[i].speed, self.roads[i].wavelength) if self.roads else f
            if key in seen:
                continue
            seen.add(key)
            stem = self.roads[i].stem() if self.roads else f"{f:g}hz".replace(".", "p")
            out.append((self.frequency_label(i), stem, list(range(i * n, (i + 1) * n))))
        return out


@dataclass(repr=False)
class PlanResult:
    """Every point's last cycle and characteristics.

    ``summary`` is a DataFrame, one row a point (the columns of `cycle_metrics`,
    frequency, amplitude, road speed and wavelength where given, and validity);
    ``results`` the runs, one a point (None for a point whose solve failed);
    ``static`` the unit's static curve over the plan's travel; ``solver`` the
    settings every point ran with; ``failures`` the points whose solve failed,
    with the error (their rows in ``summary`` are invalid, ``invalid_quantity``
    "solver", ``invalid_reason`` saying why). ``valid`` is False when any point
    left the model's validity.
    """

    unit: Unit
    plan: TestPlan
    results: list[SimulationResult]
    summary: "object"
    static: StaticCurve
    solver: SolverSettings | None = None
    failures: list = field(default_factory=list)

    @property
    def valid(self) -> bool:
        return bool(self.summary["valid"].all())

    @property
    def invalid_reason(self) -> str | None:
        """Every invalid point's reason, in one sentence each (None when all are valid)."""
        bad = [(self.point_label(i), r.invalid_reason) for i, r in enumerate(self.results) if r is not None and not r.valid]
        bad += [(sine.label(), f"the solve failed: {error}") for sine, error in self.failures]
        return "; ".join(f"{label}: {text}" for label, text in bad) or None

    @property
    def invalid(self):
        """The rows of ``summary`` outside the model's validity."""
        return self.summary[~self.summary["valid"]]

    def point_label(self, i: int) -> str:
        """Point ``i`` as the plan states it: ``"2 Hz / 25 mm"``, or ``"36 km/h on 4 m (2.5 Hz) / 20 mm"``."""
        fi = i // len(self.plan.amplitudes)
        return f"{self.plan.frequency_label(fi)} / {self.plan.amplitudes[i % len(self.plan.amplitudes)] * 1e3:g} mm"

    def nearest_point(self, frequency: float, amplitude: float) -> int:
        """The index of the plan's point nearest (frequency, amplitude), on log scales
        (a zero amplitude only where the plan has no other)."""
        best, pick = math.inf, 0
        for i, r in enumerate(self.results):
            if r is None:
                continue
            f, a = r.experiment.frequency, r.experiment.amplitude
            d = math.log(f / frequency) ** 2 + (math.log(a / amplitude) ** 2 if a > 0 else 1e6)
            if d < best:
                best, pick = d, i
        return pick

    def cycles(self):
        """The last cycle of every point in long form: the CSV columns plus point, frequency and
        amplitude (and road speed and wavelength in a road plan)."""
        import pandas as pd

        frames = []
        for i, r in enumerate(self.results):
            if r is None:  # its solve failed: no cycle to give
                continue
            df = r.last_cycle().to_pandas()
            df.insert(0, "amplitude", r.experiment.amplitude)
            df.insert(0, "frequency", r.experiment.frequency)
            if self.plan.roads:
                road = self.plan.roads[i // len(self.plan.amplitudes)]
                df.insert(0, "wavelength", road.wavelength)
                df.insert(0, "speed", road.speed)
            df.insert(0, "point", i)
            df.attrs.clear()
            frames.append(df)
        if not frames:
            return set_attrs(pd.DataFrame(columns=["point", "frequency", "amplitude"]), self.metadata())
        return set_attrs(pd.concat(frames, ignore_index=True), self.metadata())

    def metadata(self) -> dict:
        """What the plan was: hydrogas version, unit, model, gas model, overrides,
        frequencies, amplitudes (and roads), sampling, solver settings and validity
        (JSON-safe); the header of summary.csv and cycles.csv and the tables' ``attrs``."""
        from .simulation import unit_metadata

        plan = self.plan
        solver = self.solver or next((r.solver for r in self.results if r is not None), None)
        bad = int((~self.summary["valid"]).sum()) if len(self.summary) else 0
        return unit_metadata(
            self.unit, solver,
            frequencies=list(plan.frequencies),
            amplitudes=list(plan.amplitudes),
            roads=None if not plan.roads else [{"speed": r.speed, "wavelength": r.wavelength} for r in plan.roads],
            cycles=plan.cycles,
            points_per_cycle=plan.points_per_cycle,
            valid=bad == 0,
            invalid_points=bad,
            invalid_reason=self.invalid_reason,
        )

    def __repr__(self) -> str:
        n, bad = len(self.summary), int((~self.summary["valid"]).sum())
        grid = f"{len(self.plan.groups())} {'roads' if self.plan.roads else 'frequencies'} x {len(self.plan.amplitudes)} amplitudes"
        return f"<PlanResult {self.unit.label()}: {n} points ({grid}), {'all valid' if not bad else f'{bad} invalid'}>"

    def _repr_html_(self) -> str:
        import html

        return f"<div><b>{html.escape(repr(self)[1:-1])}</b>{self.summary._repr_html_()}</div>"

    def to_xarray(self):
        """The summary as an ``xarray.Dataset`` over the plan's grid: dimensions
        ``frequency`` (or ``road``, with ``speed``, ``wavelength`` and ``frequency``
        coordinates, so that two roads of one frequency stay apart) and
        ``amplitude``; every characteristic a variable with its ``units``; the
        plan's `metadata` in the Dataset's attrs."""
        import xarray as xr

        from .columns import TABLE
        from .tables import xarray_attrs

        plan, s = self.plan, self.summary
        n_f, n_a = len(plan.frequencies), len(plan.amplitudes)
        first = "road" if plan.roads else "frequency"
        coords = {"amplitude": ("amplitude", np.asarray(plan.amplitudes), {"units": "m", "long_name": TABLE["amplitude"][1]})}
        if plan.roads:
            for name in ("speed", "wavelength", "frequency"):
                values = np.asarray([getattr(r, name) for r in plan.roads])
                coords[name] = ("road", values, {"units": TABLE[name][0], "long_name": TABLE[name][1]})
        else:
            coords["frequency"] = ("frequency", np.asarray(plan.frequencies), {"units": "Hz", "long_name": TABLE["frequency"][1]})
        skip = {"frequency", "amplitude", "speed", "wavelength"}
        variables = {}
        for name in s.columns:
            if name in skip:
                continue
            values = s[name].to_numpy().reshape(n_f, n_a)
            unit, text = TABLE.get(name, ("", ""))
            variables[name] = ((first, "amplitude"), values, {"units": unit, "long_name": text})
        return xr.Dataset(variables, coords=coords, attrs=xarray_attrs(self.metadata()))

    def to_parquet(self, path, table: str = "summary") -> None:
        """Writes the ``summary`` (or ``table="cycles"``) as Parquet with the plan's metadata in the schema."""
        from .tables import write_parquet

        frame = self.summary if table == "summary" else self.cycles()
        write_parquet(set_attrs(frame.copy(), self.metadata()), path)


def point_columns(sine: Sine, road: RoadPoint | None = None) -> dict:
    """The columns of summary.csv that say which point a row is."""
    row = {"frequency": sine.frequency, "amplitude": sine.amplitude}
    if road is not None:
        row["speed"] = road.speed
        row["wavelength"] = road.wavelength
    return row


def summary_row(sine: Sine, res: "SimulationResult | BaseException", road: RoadPoint | None = None) -> dict:
    """One row of summary.csv: the point, its last cycle's characteristics and its
    validity; for a solve that failed (``res`` the exception), empty cells (None) and the reason.
    A value undefined for the point (at amplitude 0, `UNDEFINED_AT_REST`) is None, and ``note`` says why."""
    row = point_columns(sine, road)
    if isinstance(res, BaseException):
        row.update({k: None for k in METRIC_COLUMNS})
        row.update(min_p1=None, min_p2=None, valid=False, invalid_time=getattr(res, "time", None),
                   invalid_quantity="solver", invalid_value=None, invalid_reason=f"the solve failed: {res}", note="")
        return row
    c = res.last_cycle()
    metrics = cycle_metrics(c.time, c.displacement, c.velocity, c.force, c.damping_force, sine.frequency, sine.amplitude)
    row.update(metrics)
    row["min_p1"] = res.lowest("p1")  # of the whole run, as the validity reason quotes it
    row["min_p2"] = res.lowest("p2")
    bad = res.invalid
    row["valid"] = bad is None
    row["invalid_time"] = bad["time"] if bad else None
    row["invalid_quantity"] = bad["quantity"] if bad else ""
    row["invalid_value"] = bad["value"] if bad else None
    row["invalid_reason"] = res.invalid_reason or ""
    row["note"] = AT_REST_NOTE if any(metrics[k] is None for k in UNDEFINED_AT_REST) else ""
    return row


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

    plan = plan or TestPlan()
    solver = solver or SolverSettings()
    points = plan.points()
    for _, sine in points:
        unit._core.check_sine(sine.frequency, sine.amplitude)
    check_step_budget(unit, max((s for _, s in points), key=lambda s: s.peak_velocity), plan.cycles, solver)
    chunk = max(2 * (os.cpu_count() or 1), 1)
    kept = plan.cycles if plan.keep_cycles is None else min(plan.keep_cycles, plan.cycles)
    check_memory(run_bytes(plan.cycles, plan.points_per_cycle, kept, len(points), min(chunk, len(points))), "the test plan")
    runs: list = []
    for start in range(0, len(points), chunk):
        sines = [s for _, s in points[start : start + chunk]]
        # A point whose solve fails is a row marked invalid with its reason; the rest complete.
        runs += _batch(unit, sines, plan.cycles, plan.points_per_cycle, solver, "return", plan.keep_cycles)
        if progress:
            progress(len(runs), len(points))
    failures = [(sine, r) for (_, sine), r in zip(points, runs) if isinstance(r, BaseException)]
    results = [None if isinstance(r, BaseException) else r for r in runs]
    warn_points(((_point_label(plan, fi, sine), r if r is not None else f"the solve failed: {e}")
                 for ((fi, sine), r, e) in zip(points, results, runs)), "points of the test plan")
    rows = [summary_row(sine, res if res is not None else raw, plan.roads[fi] if plan.roads else None)
            for (fi, sine), res, raw in zip(points, results, runs)]
    travel = max(plan.amplitudes) or 0.01
    curve = static_curve(unit, np.linspace(-travel, travel, 201))
    out = PlanResult(unit, plan, results, summary_frame(rows), curve, solver, failures)
    set_attrs(out.summary, out.metadata())
    return out


#: The columns `cycle_metrics` gives, empty in the row of a point whose solve failed.
METRIC_COLUMNS = tuple(cycle_metrics(*(np.array([0.0, 0.25, 0.5, 0.75, 1.0]),) * 5, 1.0, 1.0))
#: The summary's number columns that a row may leave empty (None): pandas' nullable
#: ``Float64``, whose missing value is ``<NA>`` (an empty cell in the CSV), never NaN.
MAY_BE_EMPTY = METRIC_COLUMNS + ("min_p1", "min_p2", "invalid_time", "invalid_value")


def summary_frame(rows: list[dict]):
    """The summary's rows as a DataFrame, `MAY_BE_EMPTY`'s columns nullable (empty, not NaN)."""
    import pandas as pd

    frame = pd.DataFrame(rows)
    for name in MAY_BE_EMPTY:
        if name in frame:
            frame[name] = frame[name].astype("Float64")
    return frame


def _point_label(plan: TestPlan, fi: int, sine: Sine) -> str:
    """``"2 Hz / 25 mm"``, or a road's ``"36 km/h on 4 m (2.5 Hz) / 20 mm"`` (as `PlanResult.point_label`)."""
    return f"{plan.frequency_label(fi)} / {sine.amplitude * 1e3:g} mm"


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


__all__ = ["PAPER_AMPLITUDES", "PAPER_FREQUENCIES", "PlanResult", "RoadPoint", "TestPlan", "linear_spring", "point_columns", "run_test_plan", "summary_row"]
