"""The ride-limited speed: absorbed power against speed on each ISO 8608 class, and
the speed where it reaches 6 W (docs/vehicle.md section 7), in one batch."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..errors import ExcitationError
from ..tables import _plain
from .absorbed_power import DEFAULT_BODY, LIMIT_W, weighting
from .road import ISO8608
from .run import DEFAULT_SAMPLE_RATE, distance_si, ride_batch, speed_si
from .vehicle import Vehicle, load_vehicle

#: The series ride-limit needs (the rest stay in the core).
LIMIT_COLUMNS = ("time", "seat_acc", "hull_pitch_acc")


@dataclass(frozen=True)
class RideLimit:
    """``table``: one row a (class, speed (m/s)): absorbed power (W, on the run's weighting;
    ``absorbed_power_chrono`` on Project Chrono's filter whatever the weighting), seat weighted
    r.m.s. (m/s^2), VDV, comfort, validity; ``limits``: one row a class: its G_d(n0) (``gd0``, m^3)
    and the speed (``limit_speed``, m/s) where the absorbed power reaches the
    limit, interpolated linearly between the bracketing speeds (NaN when it is not
    reached in the range; ``note`` says which side)."""

    table: object
    limits: object
    vehicle: Vehicle
    limit_w: float
    weighting: str = "body"


def limit_speed(speeds, power, limit: float = LIMIT_W) -> tuple[float, str]:
    """The first speed where ``power`` (against increasing ``speeds``) reaches ``limit``,
    linearly interpolated; NaN and a note when it is not reached or already exceeded."""
    v = np.asarray(speeds, dtype=float)
    p = np.asarray(power, dtype=float)
    if not np.isfinite(p[0]):
        return math.nan, f"the run at {v[0] * 3.6:.3g} km/h failed"
    if p[0] >= limit:
        return math.nan, f"above {limit:g} W already at {v[0] * 3.6:.3g} km/h"
    for k in range(1, len(v)):
        if not np.isfinite(p[k]):
            return math.nan, f"below {limit:g} W up to {v[k - 1] * 3.6:.3g} km/h; the run at {v[k] * 3.6:.3g} km/h failed"
        if p[k] >= limit:
            t = (limit - p[k - 1]) / (p[k] - p[k - 1])
            return float(v[k - 1] + t * (v[k] - v[k - 1])), ""
    return math.nan, f"below {limit:g} W up to {v[-1] * 3.6:.3g} km/h"


def ride_limit(vehicle: "Vehicle | str", classes: Sequence[str] = ("C", "D", "E", "F"), speeds=None,
               distance="1 km", seed: int = 0, solver=None, *, sample_rate: float = DEFAULT_SAMPLE_RATE,
               suspension: str | None = None, settle: float = 0.0, limit_w: float = LIMIT_W,
               progress: Callable[[int, int], None] | None = None, body=DEFAULT_BODY) -> RideLimit:
    """Absorbed power and seat weighted r.m.s. at every speed on every class (one
    ``ride_batch`` across the cores); the ride-limited speed of each class. ``speeds``
    may carry units (``["10 km/h", "20 km/h"]``; a bare number is m/s); default 5 to 60 km/h
    in steps of 5. ``body``: the absorbed-power weighting the limit is read on (the body
    model by default, ``"chrono"`` for Project Chrono's filter; docs/vehicle.md section 6.3).
    ``progress(done, total)`` as each ride ends."""
    import pandas as pd

    body = weighting(body)
    if not (isinstance(limit_w, (int, float)) and math.isfinite(limit_w) and limit_w > 0):
        raise ExcitationError(f"limit_w: must be a positive number of watts, got {limit_w!r}")
    v = load_vehicle(vehicle, suspension=suspension) if not isinstance(vehicle, Vehicle) or suspension else vehicle
    roads = [ISO8608(c, seed=seed) for c in classes]
    if not roads:
        raise ExcitationError("classes: the list is empty")
    speeds = [f"{v} km/h" for v in range(5, 65, 5)] if speeds is None else list(speeds)
    vs = sorted(speed_si(s) for s in speeds)  # a bare number is m/s, as everywhere
    if len(set(vs)) != len(vs):
        raise ExcitationError("speeds: a speed is given twice")
    d = distance_si(distance)
    jobs = [(r, s, d) for r in roads for s in vs]
    results = ride_batch(v, jobs, solver=solver, sample_rate=sample_rate, settle=settle, errors="return",
                         columns=list(LIMIT_COLUMNS), measures=False, progress=progress)
    rows = []
    for (road, s, _), res in zip(jobs, results):
        row = {"road_class": road.road_class, "speed": s}
        if isinstance(res, BaseException):
            row.update({"absorbed_power": math.nan, "absorbed_power_chrono": math.nan,
                        "seat_weighted_rms": math.nan, "valid": False,
                        "invalid_reason": str(res)})
        else:
            from .measures import ride_measures  # only what ride-limit reads: comfort at the seat

            m = ride_measures({k: res.data[k] for k in LIMIT_COLUMNS if k in res.data}, res.sample_rate, 0, [],
                              pitch="hull_pitch_acc" in res.data and v.spec["hull"].get("pitch_inertia", 0) > 0,
                              settle=settle, body=body)
            row.update({"absorbed_power": m["absorbed_power"], "absorbed_power_chrono": m["absorbed_power_chrono"],
                        "seat_weighted_rms": m["seat_weighted_rms"],
                        "seat_vdv": m["seat_vdv"], "comfort": m["comfort"], "valid": res.valid,
                        "invalid_reason": res.invalid_reason})
        rows.append(row)
    table = pd.DataFrame(rows, columns=LIMIT_TABLE)  # the same columns however many rides failed
    table.attrs.update(_plain(_limit_record(v, roads, vs, d, seed, sample_rate, settle, limit_w, body, solver)))
    limits = []
    for road in roads:
        part = table[table["road_class"] == road.road_class]
        speed, note = limit_speed(part["speed"].to_numpy(), part["absorbed_power"].to_numpy(), limit_w)
        limits.append({"road_class": road.road_class, "gd0": road.g_d0, "limit_speed": speed, "note": note})
    limits = pd.DataFrame(limits)
    limits.attrs.update(table.attrs)
    return RideLimit(table, limits, v, limit_w, getattr(body, "name", "custom"))


#: ride_limit.csv's columns.
LIMIT_TABLE = ["road_class", "speed", "absorbed_power", "absorbed_power_chrono", "seat_weighted_rms", "seat_vdv", "comfort",
               "valid", "invalid_reason"]


def _limit_record(v, roads, speeds, distance, seed, sample_rate, settle, limit_w, body, solver) -> dict:
    from .. import __version__
    from ..quantities import to_si
    from .run import _settings, _solver_record

    return {"hydrogas_version": __version__, "vehicle": v.name, "vehicle_source": v.source, "overrides": dict(v.overrides),
            "suspension": v.suspension, "classes": [r.road_class for r in roads], "seed": seed, "speeds": list(speeds),
            "distance": distance, "sample_rate": to_si(sample_rate, "Hz", "sample_rate"), "settle": to_si(settle, "s", "settle"),
            "limit_w": limit_w,
            "weighting": getattr(body, "name", "custom"), "solver": _solver_record(*_settings(solver))}


__all__ = ["RideLimit", "limit_speed", "ride_limit"]
