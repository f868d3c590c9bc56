"""A ride's result: the series at their sample times, the measures, the summary row."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..columns import RIDE_HULL_SERIES, RIDE_STATION_SERIES
from ..errors import ParameterError
from ..tables import _plain, write_parquet, xarray_attrs
from ..validity import reason
from .measures import flat, ride_measures

#: Series of the hull (SI): time (s), distance of the front station (m), heave (m), pitch (rad, nose up),
#: their accelerations, and the vertical acceleration at the driver's seat (m/s^2).
HULL_COLUMNS = ("time", "distance", "hull_heave", "hull_pitch", "hull_heave_acc", "hull_pitch_acc", "seat_acc")
#: Series of each station i (the core's names, suffixed _i): `hydrogas.columns.RIDE_STATION_SERIES`.
STATION_COLUMNS = tuple(RIDE_STATION_SERIES)
UNITS = {name: unit for name, (unit, _) in {**RIDE_HULL_SERIES, **RIDE_STATION_SERIES}.items()}
#: The series the ride measures read (docs/vehicle.md section 6), kept whatever ``columns`` asks.
MEASURE_HULL_COLUMNS = ("time", "seat_acc", "hull_pitch_acc")
MEASURE_STATION_COLUMNS = ("wheel_travel", "tyre_force", "stop_force", "unit_power")


def select_columns(names, n_stations: int) -> list[str]:
    """The full names (``time`` first, then in the core's order) of the series ``names`` asks for:
    a hull series (``seat_acc``), a station's (``wheel_travel_2``), or a station series for every
    station (``wheel_travel``). An unknown name is a `ParameterError` naming it, with the nearest."""
    import difflib

    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    full = list(RIDE_HULL_SERIES) + [f"{c}_{i}" for i in range(n_stations) for c in RIDE_STATION_SERIES]
    wanted = {"time"}
    for name in names:
        if not isinstance(name, str):
            raise ParameterError(f"columns: expected series names, got {name!r}", "columns")
        if name in RIDE_STATION_SERIES:
            wanted.update(f"{name}_{i}" for i in range(n_stations))
        elif name in full:
            wanted.add(name)
        else:
            near = difflib.get_close_matches(name, list(RIDE_HULL_SERIES) + list(RIDE_STATION_SERIES) + full, n=1)
            hint = f" (did you mean '{near[0]}'?)" if near else ""
            raise ParameterError(
                f"columns: '{name}' is not a ride series{hint}; known: {', '.join(RIDE_HULL_SERIES)}, and per station "
                f"{', '.join(RIDE_STATION_SERIES)} (all stations, or one as NAME_i, i from 0 to {n_stations - 1})", "columns")
    return [n for n in full if n in wanted]


def measure_columns(n_stations: int) -> list[str]:
    return list(MEASURE_HULL_COLUMNS) + [f"{c}_{i}" for i in range(n_stations) for c in MEASURE_STATION_COLUMNS]


def station_reason(invalid) -> str | None:
    """The validity sentence (hydrogas.validity's one wording) for the core's ride record
    ``(t, "stations[0].p1", value)``: ``stations[0]: the rebound-chamber pressure p1 fell
    below zero absolute at t = 63.3913 s: real oil cavitates there``; None for another form."""
    try:
        t, what, value = invalid
        station, _, quantity = str(what).rpartition(".")
        sentence = reason({"time": float(t), "quantity": quantity, "value": float(value)})
    except (TypeError, ValueError):
        return None
    return f"{station}: {sentence}" if station else sentence


@dataclass(frozen=True)
class RideResult:
    """One ride: ``data`` (name -> array, SI, the core's columns), the run's
    settings, and the measures computed from them (docs/vehicle.md section 6).

    ``valid`` is False where a unit left its model's validity (a pressure below
    zero absolute, a chamber emptied); ``invalid_reason`` says which and when.
    """

    data: dict
    vehicle: object
    road: object
    speed: float
    distance: float
    sample_rate: float
    meta: dict = field(default_factory=dict)
    settle: float = 0.0

    def __getattr__(self, name):
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(name)

    def __len__(self) -> int:
        return len(self.data["time"])

    @property
    def valid(self) -> bool:
        return bool(self.meta.get("valid", True))

    @property
    def invalid_reason(self) -> str:
        if self.valid:
            return ""
        return station_reason(self.meta.get("invalid")) or str(self.meta.get("invalid_reason") or "outside the model's validity")

    @property
    def n_stations(self) -> int:
        return self.vehicle.n_stations

    def station(self, i: int) -> dict:
        """Station ``i``'s series (0-based, as the columns' suffix), without the suffix."""
        if not (isinstance(i, (int, np.integer)) and not isinstance(i, bool) and 0 <= i < self.n_stations):
            raise ParameterError(f"station: {i!r} is not a station of {self.vehicle.name} (0 to {self.n_stations - 1})", "station")
        return {c: self.data[f"{c}_{i}"] for c in STATION_COLUMNS if f"{c}_{i}" in self.data}

    @cached_property
    def static_tyre_forces(self) -> list[float]:
        static = self.vehicle.static_state()
        return [float(s["tyre_force"]) for s in static["stations"]]

    @cached_property
    def measures(self) -> dict:
        """The ride measures (see `hydrogas.ride.measures.ride_measures`)."""
        pitch = self.vehicle.spec["hull"].get("pitch_inertia", 0.0) > 0
        return ride_measures(self.data, self.sample_rate, self.n_stations, self.static_tyre_forces, pitch=pitch,
                             settle=self.settle)

    def describe(self) -> list[str]:
        """The ride in a few lines: what rode where, the seat's measures, the wheels' (each a
        station's own, at the station where it is largest), and the validity where it is left."""
        m = self.measures
        lines = [
            f"{self.vehicle.name} ({self.vehicle.suspension}) on {self.road.label()} at {self.speed * 3.6:.4g} km/h, {self.distance:.4g} m",
            f"seat: a_w {m['seat_weighted_rms']:.3g} m/s^2 ({m['comfort']}), MTVV {m['seat_mtvv']:.3g} m/s^2, "
            f"VDV {m['seat_vdv']:.3g} m/s^1.75, absorbed power {m['absorbed_power']:.3g} W",
            f"wheels: travel {m['wheel_travel_min'] * 1e3:.1f} to {m['wheel_travel_max'] * 1e3:.1f} mm, dynamic tyre load "
            f"r.m.s. {m['dynamic_tyre_load_max']:.3g} of static, off the ground {m['lift_off_share_max'] * 100:.3g} % of the time"
            + (f", {m['stop_contacts']} stop contact{'' if m['stop_contacts'] == 1 else 's'}" if "stop_contacts" in m else ""),
        ]
        if not self.valid:
            lines.append(f"outside the model's validity: {self.invalid_reason}")
        return lines

    def __repr__(self) -> str:
        return f"<RideResult {'; '.join(self.describe())}; {len(self)} samples at {self.sample_rate:g} Hz>"

    def metadata(self) -> dict:
        """What the ride was: hydrogas version, vehicle (file, overrides, suspension, each
        station's unit), road, speed, distance, sampling, settle, solver and validity
        (JSON-safe); the header of its CSV files, its Parquet's and frames' ``attrs``."""
        from .. import __version__

        v = self.vehicle
        units = [None if u is None else {"unit": u.name, "model": u.model, "gas_model": u.gas, "source": u.source,
                                         "overrides": dict(u.overrides)} for u in v.units]
        return {
            "hydrogas_version": __version__,
            "vehicle": v.name,
            "vehicle_source": v.source,
            "overrides": dict(v.overrides),
            "suspension": v.suspension,
            "station_units": units,
            "road": self.road.label(),
            "road_seed": getattr(self.road, "seed", None),
            "speed": self.speed,
            "distance": self.distance,
            "sample_rate": self.sample_rate,
            "settle": self.settle,
            "solver": self.meta.get("solver", {}),
            "valid": self.valid,
            "invalid_reason": self.invalid_reason or None,
        }

    def units(self) -> dict:
        """Each series' unit (SI)."""
        out = {}
        for c in self.columns():
            base, _, tail = c.rpartition("_")
            out[c] = UNITS.get(c, UNITS.get(base, "") if tail.isdigit() else "")
        return out

    def _settings_row(self) -> dict:
        return {"vehicle": self.vehicle.name, "suspension": self.vehicle.suspension, "road": self.road.label(),
                "speed": self.speed, "distance": self.distance, "duration": float(self.data["time"][-1]),
                "valid": self.valid, "invalid_reason": self.invalid_reason}

    @property
    def summary(self):
        """A one-row DataFrame: the run's settings and every measure (per station suffixed _i)."""
        import pandas as pd

        frame = pd.DataFrame([{**self._settings_row(), **flat(self.measures)}])
        frame.attrs.update(_plain(self.metadata()))
        return frame

    def columns(self) -> list[str]:
        return [k for k, v in self.data.items() if np.ndim(v) == 1]

    def to_pandas(self):
        """A DataFrame of every series (SI; per station suffixed _i)."""
        import pandas as pd

        frame = pd.DataFrame({k: self.data[k] for k in self.columns()})
        frame.attrs.update(_plain({**self.metadata(), "units": self.units()}))
        return frame

    def to_xarray(self):
        """An xarray Dataset: the hull's series on ``time``, the stations' on ``(time, station)``."""
        import xarray as xr

        t = self.data["time"]
        coords = {"time": t, "station": [s["name"] for s in self.vehicle.spec["stations"]]}
        variables = {}
        for c in self.columns():
            if c == "time":
                continue
            base, _, tail = c.rpartition("_")
            if base in STATION_COLUMNS and tail.isdigit():
                continue
            variables[c] = (("time",), self.data[c], {"units": UNITS.get(c, "")})
        for c in STATION_COLUMNS:
            names = [f"{c}_{i}" for i in range(self.n_stations)]
            if all(n in self.data for n in names):
                variables[c] = (("time", "station"), np.column_stack([self.data[n] for n in names]), {"units": UNITS.get(c, "")})
        attrs = xarray_attrs(self.metadata())
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    def to_parquet(self, path: "str | Path", columns=None) -> Path:
        """Writes every series (or those ``columns`` names, as `select_columns` reads them) to a
        Parquet file, whole or not at all."""
        frame = self.to_pandas()
        if columns is not None:
            attrs = frame.attrs
            frame = frame[[c for c in select_columns(columns, self.n_stations) if c in frame.columns]]
            frame.attrs = {**attrs, "units": {c: attrs["units"][c] for c in frame.columns}}
        return write_parquet(frame, path)


__all__ = ["HULL_COLUMNS", "RideResult", "STATION_COLUMNS", "UNITS", "measure_columns", "select_columns"]
