"""Driving a vehicle over a road: `ride` and `ride_batch` (the whole run in the core)."""

from __future__ import annotations

import math
import warnings
from typing import Callable, Sequence

import numpy as np

from ..errors import ExcitationError, HydrogasError, ParameterError
from ..quantities import to_si
from ..simulation import SolverSettings
from .result import RideResult, measure_columns, select_columns
from .road import ISO8608, Road, parse
from .vehicle import Vehicle, load_vehicle
from ..validity import warn_if_invalid, warn_points

#: Samples a second of the series (Hz): above twice the ISO 2631-1 band limit (100 Hz)
#: would need more; 200 Hz keeps every weighting's band up to 80 Hz below Nyquist.
DEFAULT_SAMPLE_RATE = 200.0
#: The top of the ISO 2631-1 weightings' band (Hz).
WEIGHTING_BAND = 80.0
#: Road generated beyond the run (m), so that the rear station never runs off its end.
ROAD_MARGIN = 10.0
#: Series a `ride_batch` call holds at once before it hands them over (bytes).
CHUNK_BYTES = 6e8


def speed_si(speed) -> float:
    v = to_si(speed, "m/s", "speed")
    if not v > 0:
        raise ExcitationError(f"speed: must be positive, got {speed!r}")
    return v


def distance_si(distance) -> float:
    d = to_si(distance, "m", "distance")
    if not d > 0:
        raise ExcitationError(f"distance: must be positive, got {distance!r}")
    return d


def sample_rate_si(rate) -> float:
    r = to_si(rate, "Hz", "sample_rate")
    if not (math.isfinite(r) and r > 0):
        raise ParameterError(f"sample_rate: must be positive, got {rate!r}", "sample_rate")
    if r < 2 * WEIGHTING_BAND:
        warnings.warn(f"sample_rate: {r:g} Hz samples the seat below twice ISO 2631-1's {WEIGHTING_BAND:g} Hz band: "
                      f"its weighted measures miss the band above {r / 2:g} Hz", stacklevel=4)
    return r


def _warn_if_the_wheels_ring_past_nyquist(vehicle: Vehicle, rate: float) -> None:
    """A wheel on its tyre rings at least at sqrt(k_t / m_w) / 2 pi; the samples cannot show a
    ring above half their rate, so the tyre's series (and its measures) would alias it."""
    for i, st in enumerate(vehicle.spec["stations"]):
        ring = math.sqrt(st["tyre_stiffness"] / st["wheel_mass"]) / (2 * math.pi)
        if ring > rate / 2:
            warnings.warn(f"stations[{i}]: the wheel on its tyre (tyre_stiffness {st['tyre_stiffness']:.4g} N/m, wheel_mass "
                          f"{st['wheel_mass']:.4g} kg) rings at {ring:.4g} Hz or more, above the {rate / 2:g} Hz that "
                          f"{rate:g} Hz samples show: the tyre's series and measures alias it (check the tyre, or raise "
                          "sample_rate)", stacklevel=4)
            return


def settle_si(settle, duration: float) -> float:
    """The time the measures leave out (s), checked against the run's ``duration``."""
    t = to_si(settle, "s", "settle")
    if not (math.isfinite(t) and t >= 0):
        raise ParameterError(f"settle: must be zero or positive, got {settle!r}", "settle")
    if t >= duration:
        raise ParameterError(f"settle: {t:g} s leaves nothing of a {duration:.4g} s run", "settle")
    return t


def _road(road, seed) -> Road:
    r = parse(road, seed=seed) if isinstance(road, str) else road
    if not isinstance(r, Road):
        raise ExcitationError(f"road: expected a road object or a form such as 'iso8608:D', got {road!r}")
    if seed is not None and isinstance(r, ISO8608) and r.seed != seed:
        r = r.with_seed(seed)
    return r


def wheelbase(vehicle: Vehicle) -> float:
    xs = [s["x"] for s in vehicle.spec["stations"]]
    return max(xs) - min(xs)


def sample_times(speed: float, distance: float, sample_rate: float) -> np.ndarray:
    duration = distance / speed
    n = int(math.floor(duration * sample_rate + 1e-9))
    if n < 8:
        raise ExcitationError(f"distance: {distance:g} m at {speed:g} m/s is {duration:.3g} s, too short a run to sample")
    if n > 20_000_000:
        raise ExcitationError(f"distance: {n} samples is more than 2e7; shorten the run or lower sample_rate")
    return np.arange(n + 1) / sample_rate


class Job:
    """One ride, checked and ready for the core: vehicle, road dict, speed, times."""

    def __init__(self, vehicle, road, speed, distance, seed=None, sample_rate=DEFAULT_SAMPLE_RATE, suspension=None,
                 settle=0.0):
        self.vehicle = load_vehicle(vehicle, suspension=suspension) if not isinstance(vehicle, Vehicle) or suspension else vehicle
        self.road = _road(road, seed)
        self.speed = speed_si(speed)
        self.distance = distance_si(distance)
        self.sample_rate = sample_rate_si(sample_rate)
        self.times = sample_times(self.speed, self.distance, self.sample_rate)
        self.settle = settle_si(settle, float(self.times[-1]))
        _warn_if_the_wheels_ring_past_nyquist(self.vehicle, self.sample_rate)
        self.road.check_reach(self.distance)  # the front station's last point (docs/vehicle.md section 2)
        self.road_spec = self.road.to_spec(length=self.distance + wheelbase(self.vehicle) + ROAD_MARGIN)

    def check(self) -> "Job":
        self.vehicle.check()
        return self

    def result(self, data: dict, solver: dict | None = None) -> RideResult:
        meta = dict(data.pop("meta", {}) or {}, solver=solver or {})
        return RideResult(data, self.vehicle, self.road, self.speed, self.distance, self.sample_rate, meta, self.settle)


def _settings(solver) -> tuple:
    """``(rtol, atol, method, step_budget)`` for the core; None leaves the core's ride defaults
    (the integrator RODAS4 on a ride, docs/vehicle.md section 8)."""
    if solver is None:
        return None, None, None, None
    if isinstance(solver, SolverSettings):
        return solver.rtol, solver.atol, solver.method, solver.step_budget
    if isinstance(solver, dict):
        unknown = set(solver) - {"rtol", "atol", "method", "step_budget"}
        if unknown:
            raise HydrogasError(f"solver: unknown setting {sorted(unknown)[0]!r} (known: rtol, atol, method, step_budget)")
        SolverSettings(**solver)  # the same checks
        return solver.get("rtol"), solver.get("atol"), solver.get("method"), solver.get("step_budget")
    raise HydrogasError(f"solver: expected SolverSettings or a dict of its fields, got {solver!r}")


def _solver_record(rtol, atol, method, budget) -> dict:
    """What the integrator ran with: the settings given, the core's ride defaults for the rest."""
    from .. import _core

    d_method, d_rtol, d_atol, d_budget = _core.RIDE_DEFAULTS
    return {"method": method or d_method, "rtol": d_rtol if rtol is None else rtol, "atol": d_atol if atol is None else atol,
            "step_budget": d_budget if budget is None else budget}


def _kept(columns, n_stations: int, measures: bool = True) -> tuple[list[str] | None, list[str] | None]:
    """``(wanted, recorded)``: the full names ``columns`` asks for, and those the core records
    (with the series the measures read, unless ``measures`` is off); both None for every series."""
    if columns is None:
        return None, None
    wanted = select_columns(columns, n_stations)
    if not measures:
        return wanted, wanted
    extra = set(measure_columns(n_stations))
    return wanted, [c for c in select_columns(list(set(wanted) | extra), n_stations)]


def _trim(result: RideResult, wanted: list[str] | None, measures: bool = True) -> RideResult:
    """The measures computed from the series they read, then only ``wanted`` kept."""
    if wanted is not None:
        if measures:
            result.measures  # noqa: B018 (cached on the result)
        for k in [k for k in result.data if k not in wanted and k != "meta"]:
            del result.data[k]
    return result


def ride(vehicle: "Vehicle | str", road: "Road | str", speed, distance, seed: int | None = None,
         solver: SolverSettings | dict | None = None, *, sample_rate: float = DEFAULT_SAMPLE_RATE,
         suspension: str | None = None, settle: float = 0.0, columns: Sequence[str] | None = None) -> RideResult:
    """Drives ``vehicle`` over ``road`` at ``speed`` for ``distance`` (values may carry
    units: ``"30 km/h"``, ``"1 km"``), from its static equilibrium.

    ``road`` is a road object or the command line's form (``"iso8608:D"``); ``seed``
    sets an ISO 8608 road's. ``suspension`` swaps the units for torsion bars
    (``"torsion-bar"``). The series are sampled at ``sample_rate`` Hz; the measures
    skip the first ``settle`` seconds.

    ``columns`` keeps only some series (for long runs): names of
    `hydrogas.columns.RIDE_HULL_SERIES` (``"seat_acc"``), of
    `hydrogas.columns.RIDE_STATION_SERIES` for every station (``"wheel_travel"``) or one
    (``"wheel_travel_2"``); ``time`` always. The core records only those and the few the
    measures read (which it drops once the measures are taken), so a run holds no more in
    memory. An unknown name is a one-line `ParameterError` before any work.

    Examples
    --------
    >>> import hydrogas as hg
    >>> res = hg.ride("bmr-quarter", hg.road.ISO8608("D", seed=1), "30 km/h", "200 m")  # doctest: +SKIP
    >>> res.summary[["seat_weighted_rms", "absorbed_power"]]                              # doctest: +SKIP
    """
    from .. import _core

    job = Job(vehicle, road, speed, distance, seed, sample_rate, suspension, settle)
    wanted, recorded = _kept(columns, job.vehicle.n_stations)
    job.check()
    rtol, atol, method, budget = _settings(solver)
    where = f"{job.vehicle.name} ({job.vehicle.suspension}) on {job.road.label()} at {job.speed * 3.6:.3g} km/h"
    try:
        data = _core.ride(job.vehicle.core, job.road_spec, job.speed, job.times, rtol, atol, method, budget, recorded)
    except HydrogasError as exc:
        raise type(exc)(f"{where}: {exc}") from None
    result = _trim(job.result(data, _solver_record(rtol, atol, method, budget)), wanted)
    warn_if_invalid(result, where)
    return result


def _job(item, k: int) -> tuple:
    """A batch's ``(road, speed, distance)``."""
    if not (isinstance(item, (tuple, list)) and len(item) == 3):
        raise ExcitationError(f"jobs[{k}]: expected (road, speed, distance), got {item!r:.80}")
    return tuple(item)


def ride_batch(vehicle: "Vehicle | str", jobs: Sequence[tuple], seed: int | None = None,
               solver: SolverSettings | dict | None = None, *, sample_rate: float = DEFAULT_SAMPLE_RATE,
               suspension: str | None = None, settle: float = 0.0, errors: str = "raise",
               columns: Sequence[str] | None = None, measures: bool = True,
               progress: Callable[[int, int], None] | None = None) -> list:
    """Every ``(road, speed, distance)`` in ``jobs`` on ``vehicle``, in parallel over the
    cores in the core. ``errors="return"`` puts a failed run's exception in its place.
    ``columns`` as `ride`'s; with ``measures=False`` the core records only ``columns`` and
    the results' measures are left to what they hold (ride-limit reads the seat's alone).
    ``progress(done, total)`` is called as each ride ends (from the core's threads, one at
    a time; what it raises is dropped)."""
    from .. import _core

    if errors not in ("raise", "return"):
        raise HydrogasError(f"errors: must be 'raise' or 'return', got {errors!r}")
    if not jobs:
        raise ExcitationError("jobs: the list is empty")
    v = load_vehicle(vehicle, suspension=suspension) if not isinstance(vehicle, Vehicle) or suspension else vehicle
    prepared = [Job(v, *_job(item, k), seed=seed, sample_rate=sample_rate, settle=settle) for k, item in enumerate(jobs)]
    wanted, recorded = _kept(columns, v.n_stations, measures)
    v.check()
    rtol, atol, method, budget = _settings(solver)
    # In chunks of about CHUNK_BYTES of series each, so that a long batch's series never sit in memory
    # all at once (each chunk runs in parallel over the cores; only ``columns`` of it are kept).
    chunks, current, size = [], [], 0.0
    width = 8.0 * (len(recorded) if recorded is not None else 12 + 20 * v.n_stations)
    for job in prepared:
        need = len(job.times) * width
        if current and size + need > CHUNK_BYTES:
            chunks.append(current)
            current, size = [], 0.0
        current.append(job)
        size += need
    chunks.append(current)
    record = _solver_record(rtol, atol, method, budget)
    raw = []
    ended = [0]

    def one_ended():  # the core calls it holding the GIL: one at a time
        ended[0] += 1
        progress(ended[0], len(prepared))

    for chunk in chunks:
        got = _core.ride_batch(v.core, [(j.road_spec, j.speed, j.times) for j in chunk], rtol, atol, method, budget, recorded,
                               one_ended if progress else None)
        raw += [item if isinstance(item, BaseException) else _trim(job.result(item, record), wanted, measures)
                for job, item in zip(chunk, got)]
    out = []
    for job, item in zip(prepared, raw):
        if isinstance(item, BaseException):
            if errors == "raise":
                raise type(item)(f"{job.road.label()} at {job.speed * 3.6:.3g} km/h: {item}")
            out.append(item)
            continue
        out.append(item)
    # Counted out of every ride; one that failed is the caller's to report, not a validity warning.
    warn_points([(f"{j.road.label()} at {j.speed * 3.6:.3g} km/h", None if isinstance(r, BaseException) else r)
                 for j, r in zip(prepared, out)], f"rides of {v.name} ({v.suspension})")
    return out


__all__ = ["DEFAULT_SAMPLE_RATE", "Job", "ride", "ride_batch"]
