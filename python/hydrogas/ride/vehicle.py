"""Vehicle files: TOML with units, read into the core's vehicle dict (docs/vehicle.md sections 3-4).

A vehicle file holds the hull, the wheel stations and the suspension option::

    name = "bmr-pitch"
    suspension = "unit"               # or "torsion-bar" (docs/vehicle.md section 4.4)

    [hull]
    mass = "19.2 t"
    pitch_inertia = "62000 kg m^2"
    length = "6.5 m"                  # positions below are measured back from the hull's front
    cg = "3.0 m"
    seat = "1.0 m"                    # the driver's seat

    [station_defaults]                # every [[station]] starts from these
    unit = "bmr"                      # built-in unit, or a parameter file (relative to this file)
    wheel_mass = "250 kg"
    ...
    [station_defaults.arm]            # or mounting = "direct"
    length = "0.5 m"
    ...

    [[station]]
    name = "1"
    position = "0.9 m"

Values carry units (a bare number is SI). Errors name the file, line and key
(``bmr-pitch.toml:31: station[2].tyre_stiffness: must be positive``) and
suggest the nearest known key for a misspelt one; the unit files go through
`hydrogas.load_unit` with its own rules.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import HydrogasError, ParameterError
from ..parameters import BUILT_IN as UNIT_FILES, Unit, load_unit, read_toml
from ..quantities import to_si

BUILT_IN = {"bmr-quarter": "bmr-quarter.toml", "bmr-pitch": "bmr-pitch.toml"}
SUSPENSIONS = ("unit", "torsion-bar")
MOUNTINGS = ("direct", "trailing-arm")

TOP_KEYS = {"name": str, "description": str, "gravity": "m/s^2", "suspension": str,
            "hull": dict, "station_defaults": dict, "station": list, "torsion_bar": dict}
HULL_KEYS = {"mass": "kg", "pitch_inertia": "kg*m^2", "length": "m", "cg": "m", "seat": "m"}
STATION_KEYS = {"name": str, "position": "m", "unit": str, "model": str, "set": dict, "mounting": str,
                "arm": dict, "wheel_mass": "kg", "tyre_stiffness": "N/m", "tyre_damping": "N*s/m", "tyre_contact_length": "m",
                "bump_stop": dict, "rebound_stop": dict}
ARM_KEYS = {"length": "m", "angle": "rad", "unit_hull_point": "m", "unit_arm_point": "m"}
#: A stop's force is k d + c d dd/dt (d the penetration: Hunt and Crossley's law, the unit's end stops'), so c is in N s/m^2.
STOP_KEYS = {"travel": "m", "stiffness": "N/m", "damping": "N*s/m^2"}
TORSION_KEYS = {"damping": "N*s/m", "reference_frequency": "Hz", "reference_amplitude": "m"}
#: The reference point of the torsion bar's linear damper: the paper's headline rig case (docs/physics.md section 5).
TORSION_REFERENCE = {"reference_frequency": 2.0, "reference_amplitude": 0.025}


# ---------------------------------------------------------------------------
# Where a key sits in the file (for file:line errors)


class _Locator:
    """Lines of a vehicle file's keys, by path: ``("hull", "mass")``,
    ``("station", 2, "arm", "length")``; tables and arrays of tables included."""

    def __init__(self, text: str, label: str):
        self.label = label
        self.lines: dict[tuple, int] = {}
        current: tuple = ()
        count: dict[str, int] = {}
        for number, line in enumerate(text.splitlines(), start=1):
            stripped = line.split("#", 1)[0].strip() if not line.strip().startswith(("'", '"')) else line.strip()
            array = re.match(r"^\[\[\s*([A-Za-z0-9_.\-]+)\s*\]\]", stripped)
            table = re.match(r"^\[\s*([A-Za-z0-9_.\-]+)\s*\]", stripped)
            if array:
                name = array.group(1)
                count[name] = count.get(name, -1) + 1
                current = (name, count[name])
                self.lines.setdefault(current, number)
                continue
            if table:
                parts = tuple(table.group(1).split("."))
                if parts[0] in count and parts[0] != "station_defaults":  # [station.arm] belongs to the last [[station]]
                    parts = (parts[0], count[parts[0]]) + parts[1:]
                current = parts
                self.lines.setdefault(current, number)
                continue
            key = re.match(r"^([A-Za-z0-9_.\-\"]+)\s*=", stripped)
            if key:
                path = current + tuple(key.group(1).replace('"', "").split("."))
                self.lines.setdefault(path, number)

    def where(self, path: tuple) -> str:
        path = tuple(path)
        while path:
            if path in self.lines:
                return f"{self.label}:{self.lines[path]}"
            path = path[:-1]
        return self.label


def _name(path: tuple) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


# ---------------------------------------------------------------------------
# The arm's geometry (docs/vehicle.md section 3.2)


@dataclass(frozen=True)
class TrailingArm:
    """A trailing arm: pivot on the hull, the wheel ``length`` behind it at ``angle``
    below horizontal (static); the unit from ``hull_point`` (x forward, z up, from the
    pivot) to the arm point ``arm_point`` along the arm from the pivot."""

    length: float
    angle: float
    hull_point: tuple[float, float]
    arm_point: float

    def _phi(self, travel):
        # Wheel travel (bump positive) lifts the wheel centre: w = L (sin(phi0) - sin(phi)).
        return np.arcsin(np.sin(self.angle) - np.asarray(travel, dtype=float) / self.length)

    def unit_length(self, travel=0.0):
        phi = self._phi(travel)
        dx = self.hull_point[0] + self.arm_point * np.cos(phi)
        dz = self.hull_point[1] + self.arm_point * np.sin(phi)
        return np.hypot(dx, dz)

    def displacement(self, travel, static_displacement: float = 0.0):
        """The unit's displacement ``s`` (m, extension positive) at wheel travel ``travel``."""
        return static_displacement + self.unit_length(travel) - self.unit_length(0.0)

    def motion_ratio(self, travel=0.0):
        """``ds/dw`` at ``travel``, from the geometry's derivative (negative: bump compresses)."""
        phi = self._phi(travel)
        dx = self.hull_point[0] + self.arm_point * np.cos(phi)
        dz = self.hull_point[1] + self.arm_point * np.sin(phi)
        dl_dphi = (-dx * self.arm_point * np.sin(phi) + dz * self.arm_point * np.cos(phi)) / np.hypot(dx, dz)
        dw_dphi = -self.length * np.cos(phi)
        return dl_dphi / dw_dphi

    def travel_range(self) -> tuple[float, float]:
        """Wheel travels the arm can take (the wheel reaches level with the pivot and hangs straight down)."""
        return (self.length * (math.sin(self.angle) - 1.0) + 1e-9, self.length * math.sin(self.angle))


# ---------------------------------------------------------------------------
# The vehicle


class Vehicle:
    """A vehicle read from a file: its spec (the core's dict), its units and where
    each key came from. Build with `load_vehicle`."""

    def __init__(self, spec: dict, units: list[Unit | None], *, description: str = "", source: str = "",
                 locator: _Locator | None = None, suspension: str = "unit", torsion: dict | None = None,
                 stations: list[dict] | None = None):
        self.spec = spec
        self.units = units
        self.description = description
        self.source = source
        self.suspension = suspension
        self.torsion = dict(TORSION_REFERENCE, **(torsion or {}))
        self._locator = locator
        self._raw_stations = stations or []
        self._core_vehicle = None
        self._static = None
        #: The overrides the vehicle was loaded with (path -> value as given), for the record.
        self.overrides: dict[str, str] = {}

    @classmethod
    def from_spec(cls, spec: dict, units: list[Unit | None] | None = None, description: str = "") -> "Vehicle":
        """A vehicle straight from the core's dict (SI); ``units`` the `Unit` of each
        station whose suspension is a unit (None for a linear one)."""
        n = len(spec.get("stations", []))
        units = list(units) if units is not None else [None] * n
        kinds = {st.get("suspension", {}).get("kind") for st in spec.get("stations", [])}
        return cls(copy.deepcopy(spec), units, description=description, source=spec.get("name", "vehicle"),
                   suspension="unit" if kinds == {"unit"} else ("torsion-bar" if kinds == {"linear"} else "mixed"))

    @property
    def name(self) -> str:
        return self.spec["name"]

    @property
    def n_stations(self) -> int:
        return len(self.spec["stations"])

    def __repr__(self) -> str:
        return f"Vehicle(name={self.name!r}, stations={self.n_stations}, suspension={self.suspension!r})"

    def where(self, path: tuple) -> str:
        return self._locator.where(path) if self._locator else (self.source or self.name)

    def arm(self, i: int) -> TrailingArm | None:
        m = self.spec["stations"][i]["mounting"]
        if m["kind"] != "trailing_arm":
            return None
        return TrailingArm(m["arm_length"], m["arm_angle"], tuple(m["unit_hull_point"]), m["unit_arm_point"])

    def motion_ratio(self, i: int, travel=0.0):
        arm = self.arm(i)
        return arm.motion_ratio(travel) if arm else -np.ones_like(np.asarray(travel, dtype=float))

    def _core_error(self, exc: HydrogasError) -> HydrogasError:
        """The core's error, prefixed with the file and line of the key it names."""
        text = str(exc)
        key = getattr(exc, "key", None) or ""
        m = re.search(r"stations\[(\d+)\](?:\.([A-Za-z_.]+))?", key) or re.search(r"stations\[(\d+)\](?:\.([A-Za-z_.]+))?", text)
        where = self.source or self.name
        named = None  # the key as the file spells it
        if m and self._locator:
            i = int(m.group(1))
            raw = self._raw_stations[i] if i < len(self._raw_stations) else {}
            mapped = _core_key_to_file(m.group(2) or "")
            path = ("station", i) + mapped
            named = _name(path)
            if mapped and mapped[0] not in raw.get("__own__", ()):  # inherited from [station_defaults]
                path = ("station_defaults",) + mapped
                named += " (from station_defaults)"
            where = self.where(path)
        else:
            h = re.search(r"hull\.([a-z_]+)", key or text)
            if h and self._locator:
                file_key = {"seat_x": "seat"}.get(h.group(1), h.group(1))
                where = self.where(("hull", file_key))
                named = f"hull.{file_key}"
        if named:
            # The core's "parameter 'stations[0].suspension': ..." as the file's key.
            text = re.sub(r"^parameter '[^']*': ", f"{named}: ", text)
        out = type(exc)(f"{where}: {text}")
        if hasattr(exc, "key"):
            out.key = exc.key
        return out

    @property
    def core(self):
        """The core's vehicle (built on first use)."""
        if self._core_vehicle is None:
            from .. import _core

            try:
                self._core_vehicle = _core.CoreVehicle(self.spec)
            except HydrogasError as exc:
                raise self._core_error(exc) from None
        return self._core_vehicle

    def static_state(self) -> dict:
        """The static equilibrium the core solves: hull offsets and every station's
        unit displacement, unit force, tyre force and motion ratio."""
        if self._static is None:
            core = self.core  # its own errors are already placed
            try:
                self._static = core.static_state()
            except HydrogasError as exc:
                raise self._core_error(exc) from None
        return self._static

    def check(self) -> "Vehicle":
        """Builds the core's vehicle and solves its static state: every error before any run."""
        self.static_state()
        return self

    def with_suspension(self, suspension: str) -> "Vehicle":
        """The same vehicle with its units (``"unit"``) or torsion bars and linear dampers
        (``"torsion-bar"``) in the units' places (docs/vehicle.md section 4.4)."""
        if suspension not in SUSPENSIONS:
            raise ParameterError(f"suspension {suspension!r}: unknown (known: {', '.join(SUSPENSIONS)})", "suspension")
        if suspension == self.suspension:
            return self
        if suspension == "unit":
            if any(u is None for u in self.units):
                raise ParameterError("suspension 'unit': this vehicle was built with linear springs only", "suspension")
            spec = copy.deepcopy(self.spec)
            for st, unit in zip(spec["stations"], self.units):
                st["suspension"] = unit_suspension(unit)
            return self._copy(spec, "unit")
        return torsion_bar_vehicle(self)

    def _copy(self, spec: dict, suspension: str) -> "Vehicle":
        twin = Vehicle(spec, self.units, description=self.description, source=self.source, locator=self._locator,
                       suspension=suspension, torsion=self.torsion, stations=self._raw_stations)
        twin.overrides = dict(self.overrides)
        return twin


def unit_suspension(unit: Unit) -> dict:
    return {"kind": "unit", "values": dict(unit.values), "model": unit.model, "gas": unit.gas}


def equivalent_damping(unit: Unit, frequency: float, amplitude: float) -> float:
    """The unit's equivalent viscous damping ``E / (pi omega A^2)`` (N s/m) of its
    steady loop on the rig at ``frequency`` and ``amplitude`` about mid-stroke."""
    from ..experiment import Sine
    from ..simulation import simulate

    res = simulate(unit, Sine(frequency, amplitude), cycles=4, points_per_cycle=720)
    c = res.last_cycle()
    # Loop area: the work the rig does on the unit over the cycle, int F_c dZ = int force ds.
    energy = float(np.trapezoid(c.force, c.displacement))
    return abs(energy) / (math.pi * 2 * math.pi * frequency * amplitude**2)


def torsion_bar_vehicle(vehicle: Vehicle) -> Vehicle:
    """``vehicle`` with each unit replaced by a linear spring of the unit's static force
    and rate at its static stroke, and a linear damper of the unit's equivalent viscous
    damping at the reference point (docs/vehicle.md section 4.4)."""
    static = vehicle.static_state()
    spec = copy.deepcopy(vehicle.spec)
    f_ref = vehicle.torsion["reference_frequency"]
    a_ref = vehicle.torsion["reference_amplitude"]
    cache: dict[int, float] = {}
    for i, (st, unit) in enumerate(zip(spec["stations"], vehicle.units)):
        if unit is None:
            continue
        s0 = float(static["stations"][i]["unit_s"])
        h = 1e-5
        force0 = float(unit.static_force(s0))
        rate = float((unit.static_force(s0 + h) - unit.static_force(s0 - h)) / (2 * h))
        if "damping" in vehicle.torsion:
            c = float(vehicle.torsion["damping"])
        else:
            key = id(unit)
            if key not in cache:
                cache[key] = equivalent_damping(unit, f_ref, a_ref)
            c = cache[key]
        # The core's linear spring is f = static_force + stiffness s + damping ds/dt with s from mid-stroke:
        # the line through (s0, f(s0)) with slope f'(s0).
        st["suspension"] = {"kind": "linear", "stiffness": rate, "damping": c, "static_force": force0 - rate * s0}
    return vehicle._copy(spec, "torsion-bar")


# ---------------------------------------------------------------------------
# Reading a file


def available_vehicles() -> list[str]:
    """Names of the built-in vehicles."""
    return sorted(BUILT_IN)


def _unknown(key: str, known, where: str, what: str) -> ParameterError:
    near = difflib.get_close_matches(key, list(known), n=1)
    hint = f" (did you mean '{near[0]}'?)" if near else f" (known: {', '.join(known)})"
    return ParameterError(f"{where}: {what}: unknown key '{key}'{hint}", key)


def _core_key_to_file(key: str) -> tuple:
    """A core spec key of a station (``tyre_stiffness``, ``mounting.arm_length``, ``bump_stop.travel``,
    ``x``) as the file's path under the station."""
    parts = tuple(p for p in key.split(".") if p)
    if not parts:
        return ()
    arm = {"arm_length": "length", "arm_angle": "angle", "unit_hull_point": "unit_hull_point", "unit_arm_point": "unit_arm_point"}
    if parts[0] == "mounting":
        return ("arm", arm[parts[1]]) if len(parts) > 1 and parts[1] in arm else ("mounting",)
    if parts[0] in arm:
        return ("arm", arm[parts[0]])
    if parts[0] == "x":
        return ("position",)
    if parts[0] == "suspension":
        return ("unit",)
    return parts


def _from_here(path: str, value):
    """An overriding unit file is the user's, so it is found from the working folder (a file's
    own ``unit`` from the vehicle file's folder)."""
    if path.rsplit(".", 1)[-1] == "unit" and isinstance(value, str) and value not in UNIT_FILES:
        here = Path(value).expanduser()
        if here.is_file():
            return str(here.resolve())
    return value


def _override_path(path: str) -> tuple[list[str], str]:
    """The tables and the key of a dotted path; past a ``set`` table the rest is one key, a
    unit parameter's own dotted name (``station_defaults.set.gas.pressure``)."""
    parts = path.split(".")
    if "set" in parts[:-1]:
        at = parts.index("set") + 1
        return parts[:at], ".".join(parts[at:])
    return parts[:-1], parts[-1]


def _apply_overrides(data: dict, overrides: Mapping[str, Any], n_stations: int) -> dict:
    """Overrides by dotted path: ``hull.mass``, ``suspension``, ``station_defaults.tyre_stiffness``,
    ``station[2].position`` (0-based) or ``station[*].wheel_mass`` (every station)."""
    data = copy.deepcopy(data)
    for path, value in overrides.items():
        m = re.match(r"^stations?\[(\*|\d+)\]\.(.+)$", path)
        if m:
            which = range(n_stations) if m.group(1) == "*" else [int(m.group(1))]
            for i in which:
                if i >= n_stations:
                    raise ParameterError(f"override '{path}': the vehicle has {n_stations} stations (0 to {n_stations - 1})", path)
                station = node = data["station"][i]
                head, leaf = _override_path(m.group(2))
                for h in head:
                    node = node.setdefault(h, {})
                node[leaf] = value
                station.setdefault("__overridden__", set()).add(m.group(2).split(".")[0])
            continue
        head, leaf = _override_path(path)
        node = data
        for h in head:
            node = node.setdefault(h, {})
            if not isinstance(node, dict):
                raise ParameterError(f"override '{path}': '{h}' is not a table", path)
        node[leaf] = value
    return data


def load_vehicle(vehicle: "str | Path | Vehicle" = "bmr-pitch", overrides: Mapping[str, Any] | None = None,
                 suspension: str | None = None) -> Vehicle:
    """A vehicle from a built-in name (``"bmr-quarter"``, ``"bmr-pitch"``) or a TOML file,
    with ``overrides`` by dotted path (``{"hull.mass": "20 t", "station[0].tyre_stiffness":
    "1.1 MN/m"}``) and the suspension (``"unit"`` or ``"torsion-bar"``, else the file's).

    Raises `ParameterError` naming the file, line and key of a bad value.
    """
    if isinstance(vehicle, Vehicle):
        if overrides:
            raise HydrogasError("overrides: give them with a vehicle's name or file, not with a loaded Vehicle")
        return vehicle.with_suspension(suspension) if suspension else vehicle
    name = str(vehicle)
    if name in BUILT_IN:
        path = Path(str(resources.files("hydrogas") / "data" / "vehicles" / BUILT_IN[name]))
        label = f"built-in vehicle '{name}' ({BUILT_IN[name]})"
    else:
        path = Path(name)
        if not path.is_file():
            raise ParameterError(f"vehicle '{name}': neither a built-in vehicle ({', '.join(available_vehicles())}) nor a vehicle file")
        label = str(path)
    data, text = read_toml(path, label, "vehicle file")
    loc = _Locator(text, label)
    stations = data.get("station", [])
    if overrides is not None and not isinstance(overrides, Mapping):
        raise ParameterError(f"overrides: expected a mapping of path to value ({{'hull.mass': '20 t'}}), got {overrides!r:.80}")
    if overrides:
        overrides = {k: _from_here(k, v) for k, v in overrides.items()}
        data = _apply_overrides(data, overrides, len(stations) if isinstance(stations, list) else 0)
    if suspension is not None:
        data["suspension"] = suspension
    vehicle = _build(data, loc, path.parent, label, name if name in BUILT_IN else path.stem)
    vehicle.overrides = {k: str(v) for k, v in (overrides or {}).items()}
    return vehicle


def _check_keys(table: dict, known: Mapping[str, Any], path: tuple, loc: _Locator, what: str) -> None:
    if not isinstance(table, dict):
        raise ParameterError(f"{loc.where(path)}: {_name(path)}: expected a table", _name(path))
    for key in table:
        if key.startswith("__"):
            continue
        if key not in known:
            raise _unknown(key, known, loc.where(path + (key,)), _name(path) if path else what)


def _quantity(table: dict, key: str, unit: str, path: tuple, loc: _Locator, *, positive=False, nonneg=False, default=None):
    if key not in table:
        if default is not None:
            return default
        raise ParameterError(f"{loc.where(path)}: {_name(path)}: missing '{key}'", key)
    raw = table[key]
    what = _name(path + (key,))
    try:
        value = to_si(raw, unit, what)
    except ParameterError as exc:
        raise ParameterError(f"{loc.where(path + (key,))}: {exc}", what) from None
    if positive and not value > 0:
        raise ParameterError(f"{loc.where(path + (key,))}: {what}: must be positive, got {raw!r}", what)
    if nonneg and value < 0:
        raise ParameterError(f"{loc.where(path + (key,))}: {what}: must not be negative, got {raw!r}", what)
    return value


def _string(table: dict, key: str, path: tuple, loc: _Locator, choices=None, default=None) -> str:
    if key not in table:
        if default is not None:
            return default
        raise ParameterError(f"{loc.where(path)}: {_name(path)}: missing '{key}'", key)
    raw = table[key]
    what = _name(path + (key,))
    if not isinstance(raw, str):
        raise ParameterError(f"{loc.where(path + (key,))}: {what}: must be a string, got {raw!r}", what)
    if choices and raw not in choices:
        near = difflib.get_close_matches(raw, list(choices), n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        raise ParameterError(f"{loc.where(path + (key,))}: {what}: {raw!r} is not one of {', '.join(choices)}{hint}", what)
    return raw


def _stop(table, path, loc) -> dict:
    _check_keys(table, STOP_KEYS, path, loc, "stop")
    return {"travel": _quantity(table, "travel", "m", path, loc, positive=True),
            "stiffness": _quantity(table, "stiffness", "N/m", path, loc, positive=True),
            "damping": _quantity(table, "damping", "N*s/m^2", path, loc, nonneg=True, default=0.0)}


def _merge(defaults: dict, own: dict) -> dict:
    out = copy.deepcopy(defaults)
    for k, v in own.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict) and k != "set":
            out[k] = _merge(out[k], v)
        elif isinstance(v, dict) and k == "set" and isinstance(out.get(k), dict):
            out[k] = {**out[k], **v}
        else:
            out[k] = copy.deepcopy(v)
    return out


def _build(data: dict, loc: _Locator, folder: Path, label: str, default_name: str) -> Vehicle:
    _check_keys(data, TOP_KEYS, (), loc, "vehicle")
    name = _string(data, "name", (), loc, default=default_name)
    description = _string(data, "description", (), loc, default="")
    suspension = _string(data, "suspension", (), loc, SUSPENSIONS, default="unit")
    gravity = _quantity(data, "gravity", "m/s^2", (), loc, positive=True, default=9.81)
    hull = data.get("hull")
    if hull is None:
        raise ParameterError(f"{label}: missing the [hull] table", "hull")
    _check_keys(hull, HULL_KEYS, ("hull",), loc, "hull")
    mass = _quantity(hull, "mass", "kg", ("hull",), loc, positive=True)
    inertia = _quantity(hull, "pitch_inertia", "kg*m^2", ("hull",), loc, nonneg=True, default=0.0)
    stations = data.get("station")
    if not isinstance(stations, list) or not stations:
        raise ParameterError(f"{label}: no wheel station (one [[station]] table a station)", "station")
    if len(stations) > 1 and inertia <= 0:
        raise ParameterError(f"{loc.where(('hull', 'pitch_inertia'))}: hull.pitch_inertia: a vehicle of {len(stations)} stations needs a positive pitch inertia", "hull.pitch_inertia")
    length = _quantity(hull, "length", "m", ("hull",), loc, positive=True, default=-1.0)
    if length < 0 and len(stations) > 1:
        raise ParameterError(f"{loc.where(('hull',))}: hull: missing 'length' (station positions are measured back from the hull's front)", "hull.length")
    cg = _quantity(hull, "cg", "m", ("hull",), loc, nonneg=True, default=0.0)
    seat = _quantity(hull, "seat", "m", ("hull",), loc, nonneg=True, default=cg)
    for key, value in (("cg", cg), ("seat", seat)):
        if length > 0 and value > length:
            raise ParameterError(f"{loc.where(('hull', key))}: hull.{key}: {value:g} m behind the front is outside the hull ({length:g} m long)", f"hull.{key}")
    defaults = data.get("station_defaults", {})
    _check_keys(defaults, STATION_KEYS, ("station_defaults",), loc, "station_defaults")
    torsion = data.get("torsion_bar", {})
    _check_keys(torsion, TORSION_KEYS, ("torsion_bar",), loc, "torsion_bar")
    torsion_si = {}
    for key, unit in TORSION_KEYS.items():
        if key in torsion:
            torsion_si[key] = _quantity(torsion, key, unit, ("torsion_bar",), loc, positive=key != "damping", nonneg=True)
    units: list[Unit | None] = []
    specs = []
    raw_stations = []
    cache: dict[tuple, Unit] = {}
    for i, own in enumerate(stations):
        path = ("station", i)
        _check_keys(own, STATION_KEYS, path, loc, "station")
        st = _merge(defaults, own)
        st["__own__"] = set(k for k in own if not k.startswith("__")) | set(own.get("__overridden__", ()))
        raw_stations.append(st)

        def p(key, st=st, i=i):
            # The path of a key: the station's own, else the defaults'.
            return ("station", i) if key in st["__own__"] else ("station_defaults",)

        sname = _string(st, "name", p("name"), loc, default=str(i + 1)) if "name" in st else str(i + 1)
        if sname in {sp["name"] for sp in specs}:
            raise ParameterError(f"{loc.where(p('name') + ('name',))}: station[{i}].name: '{sname}' names another station too "
                                 "(the series and figures tell stations apart by name)", f"station[{i}].name")
        position = _quantity(st, "position", "m", p("position"), loc, default=cg if len(stations) == 1 else None)
        if length > 0 and not 0 <= position <= length:
            raise ParameterError(f"{loc.where(p('position') + ('position',))}: station[{i}].position: {position:g} m behind the front is outside the hull (0 to {length:g} m)", f"station[{i}].position")
        unit_name = _string(st, "unit", p("unit"), loc)
        overrides = st.get("set", {})
        if not isinstance(overrides, dict):
            raise ParameterError(f"{loc.where(p('set') + ('set',))}: station[{i}].set: expected a table of unit parameters", "set")
        model = _string(st, "model", p("model"), loc, ("paper", "extended"), default="") if "model" in st else ""
        target = unit_name
        if unit_name not in UNIT_FILES:
            candidate = Path(unit_name)
            target = str(candidate if candidate.is_absolute() else folder / candidate)
        key = (target, model, tuple(sorted((k, str(v)) for k, v in overrides.items())))
        if key not in cache:
            ov = dict(overrides, **({"model": model} if model else {}))
            try:
                cache[key] = load_unit(target, overrides=ov)
            except ParameterError as exc:
                where = loc.where(p("unit") + ("unit",)) if "unit" in str(exc)[:6] or "neither" in str(exc) else loc.where(p("set") + ("set",))
                raise ParameterError(f"{where}: station[{i}].unit: {exc}", "unit") from None
        unit = cache[key]
        units.append(unit)
        mounting_kind = _string(st, "mounting", p("mounting"), loc, MOUNTINGS, default="trailing-arm" if "arm" in st else "direct")
        if mounting_kind == "direct":
            if "arm" in st["__own__"]:  # an [arm] of its own that direct mounting would leave unread
                raise ParameterError(f"{loc.where(p('arm') + ('arm',))}: station[{i}].arm: the station is mounted 'direct', "
                                     "so its arm would be ignored; mount it 'trailing-arm' or leave the arm out", f"station[{i}].arm")
            mounting = {"kind": "direct"}
        else:
            arm = st.get("arm")
            if arm is None:
                raise ParameterError(f"{loc.where(p('mounting') + ('mounting',))}: station[{i}]: mounting 'trailing-arm' needs an [arm] table", "arm")
            apath = p("arm") + ("arm",)
            _check_keys(arm, ARM_KEYS, apath, loc, "arm")
            arm_length = _quantity(arm, "length", "m", apath, loc, positive=True)
            angle = _quantity(arm, "angle", "rad", apath, loc)
            hp = arm.get("unit_hull_point")
            if not (isinstance(hp, list) and len(hp) == 2):
                raise ParameterError(f"{loc.where(apath + ('unit_hull_point',))}: station[{i}].arm.unit_hull_point: expected [x, z] (from the pivot, x forward, z up)", "unit_hull_point")
            hull_point = [to_si(v, "m", f"station[{i}].arm.unit_hull_point") for v in hp]
            arm_point = _quantity(arm, "unit_arm_point", "m", apath, loc, positive=True)
            where_arm = loc.where(apath + ("unit_arm_point",))
            if arm_point > arm_length:
                raise ParameterError(f"{where_arm}: station[{i}].arm.unit_arm_point: {arm_point:g} m along an arm of {arm_length:g} m: the unit cannot reach the arm", "unit_arm_point")
            if not abs(angle) < math.pi / 2:
                raise ParameterError(f"{loc.where(apath + ('angle',))}: station[{i}].arm.angle: must lie within +-90 degrees of horizontal", "angle")
            geo = TrailingArm(arm_length, angle, tuple(hull_point), arm_point)
            if geo.unit_length(0.0) < 1e-3 or abs(geo.motion_ratio(0.0)) < 0.05:
                raise ParameterError(f"{loc.where(apath + ('unit_hull_point',))}: station[{i}].arm.unit_hull_point: the unit cannot work the arm from there "
                                     f"(unit length {geo.unit_length(0.0):.3g} m, motion ratio {geo.motion_ratio(0.0):.3g})", "unit_hull_point")
            mounting = {"kind": "trailing_arm", "arm_length": arm_length, "arm_angle": angle,
                        "unit_hull_point": hull_point, "unit_arm_point": arm_point}
        spec = {
            "name": sname,
            "x": cg - position,
            "suspension": unit_suspension(unit),
            "mounting": mounting,
            "wheel_mass": _quantity(st, "wheel_mass", "kg", p("wheel_mass"), loc, positive=True),
            "tyre_stiffness": _quantity(st, "tyre_stiffness", "N/m", p("tyre_stiffness"), loc, positive=True),
            "tyre_damping": _quantity(st, "tyre_damping", "N*s/m", p("tyre_damping"), loc, nonneg=True, default=0.0),
            # The tyre's contact patch, over which it averages the road (docs/vehicle.md section 3.1); 0: a point.
            "tyre_contact_length": _quantity(st, "tyre_contact_length", "m", p("tyre_contact_length"), loc, nonneg=True, default=0.0),
        }
        for stop in ("bump_stop", "rebound_stop"):
            if stop in st:
                spec[stop] = _stop(st[stop], p(stop) + (stop,), loc)
        specs.append(spec)
    if inertia > 0 and not (min(sp["x"] for sp in specs) < 0 < max(sp["x"] for sp in specs)):
        behind = sorted(cg - sp["x"] for sp in specs)
        where = loc.where(("hull", "cg")) if "cg" in hull else loc.where(("hull",))
        raise ParameterError(f"{where}: hull.cg: {cg:g} m behind the front{'' if 'cg' in hull else ' (not given: the front)'} has every "
                             f"station on one side (stations from {behind[0]:g} to {behind[-1]:g} m behind the front); a hull in "
                             "pitch needs stations ahead of and behind its CG", "hull.cg")
    spec = {"name": name, "gravity": gravity,
            "hull": {"mass": mass, "pitch_inertia": inertia, "seat_x": cg - seat}, "stations": specs}
    vehicle = Vehicle(spec, units, description=description, source=label, locator=loc, suspension="unit",
                      torsion=torsion_si, stations=raw_stations)
    return vehicle.with_suspension(suspension) if suspension != "unit" else vehicle


__all__ = ["BUILT_IN", "SUSPENSIONS", "TrailingArm", "Vehicle", "available_vehicles", "equivalent_damping",
           "load_vehicle", "torsion_bar_vehicle", "unit_suspension"]
