"""Parameter sets: TOML files keyed by docs/physics.md's dotted names, units accepted.

A file holds metadata (``name``, ``model``, ``description``), the gas model
(``gas.model``: ``polytropic``, ``thermal`` or ``real``) and the parameters
as tables (``[gas] pressure = "10 MPa"``) or dotted keys. Values
are converted to SI here, once; the core checks that they make a unit.
Errors name the file and line of the offending key and suggest the nearest
valid name for a misspelt one.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from . import _core
from .display import human
from .errors import ParameterError
from .quantities import to_si

METADATA_KEYS = ("name", "model", "description", "base")
MODELS = ("paper", "extended")
#: The gas models (``gas.model``): the paper's polytropic gas, an ideal gas with
#: heat transfer, and real-gas nitrogen with heat transfer.
GAS_MODELS = ("polytropic", "thermal", "real")
BUILT_IN = {"bmr": "bmr.toml", "bmr-extended": "bmr-extended.toml"}
#: A valve's direction, as a file writes it, and as the core takes it.
DIRECTIONS = {"compression": 1.0, "rebound": -1.0}


@dataclass(frozen=True)
class ParameterInfo:
    """One row of the parameter table; ``default`` is NaN where the key is
    required, ``upper`` the largest value it may take (``inf`` for none)."""

    key: str
    symbol: str
    unit: str
    description: str
    default: float = math.nan
    upper: float = math.inf


def parameter_table(model: str = "paper") -> list[ParameterInfo]:
    """Every parameter of ``model``, in docs/physics.md order (the extended model's extras after the paper's)."""
    rows = [ParameterInfo(*row) for row in _core.parameter_table("paper")]
    if model == "extended":
        rows += [ParameterInfo(*row) for row in _core.parameter_table("extended")]
    return rows


_SPECS = {p.key: p for p in parameter_table("paper")}
_EXTRA_SPECS = {p.key: p for p in parameter_table("extended")[len(_SPECS):]}
_VALVE_SPECS = {p.key: p for p in (ParameterInfo(*row) for row in _core.parameter_table("valve"))}
_GAS_SPECS = {p.key: p for p in (ParameterInfo(*row) for row in _core.parameter_table("gas"))}


def gas_parameter_table() -> list[ParameterInfo]:
    """The thermal and real gas models' parameters (``default`` NaN: see its description)."""
    return list(_GAS_SPECS.values())


def check_gas_model(raw, where: str = "parameter 'gas.model'") -> str:
    if raw not in GAS_MODELS:
        raise ParameterError(f"{where}: unknown gas model {raw!r} (known: {', '.join(GAS_MODELS)})", "gas.model")
    return raw


def key_path(key: str) -> list[str]:
    """The TOML path of a dotted key: its parts, a valve's name kept whole
    (``valve.main.blow-off.area`` is valve ``main.blow-off``'s ``area``, the
    table ``[valve."main.blow-off"]``), as the core reads it (the leaf after the last dot).

    >>> key_path("valve.main.blow.area"), key_path("gas.pressure")
    (['valve', 'main.blow', 'area'], ['gas', 'pressure'])
    """
    parts = key.split(".")
    if parts[0] == "valve" and len(parts) > 3:
        return ["valve", ".".join(parts[1:-1]), parts[-1]]
    return parts


def spec_of(key: str, model: str = "extended") -> ParameterInfo:
    """The table row of ``key`` (``valve.<name>.<key>`` included) for ``model``; ParameterError if none."""
    if key in _SPECS:
        return _SPECS[key]
    if key in _GAS_SPECS:
        return _GAS_SPECS[key]
    if model == "extended":
        if key in _EXTRA_SPECS:
            return _EXTRA_SPECS[key]
        parts = key_path(key)
        if len(parts) == 3 and parts[0] == "valve" and parts[1] and parts[2] in _VALVE_SPECS:
            row = _VALVE_SPECS[parts[2]]
            return ParameterInfo(key, row.symbol, row.unit, row.description, row.default, row.upper)
    known = list(_SPECS) + list(_GAS_SPECS) + ["gas.model"] + (list(_EXTRA_SPECS) + [f"valve.NAME.{k}" for k in _VALVE_SPECS] if model == "extended" else [])
    near = difflib.get_close_matches(key, known, n=1)
    hint = f" (did you mean '{near[0]}'?)" if near else ""
    only = " (valid only in the extended model)" if model == "paper" and (key in _EXTRA_SPECS or key.startswith("valve.")) else ""
    raise ParameterError(f"parameter '{key}': unknown parameter{only or hint}", key)


#: Keys that may be infinite (``inf``: none of it), as TOML writes a bare ``inf``.
MAY_BE_INFINITE = ("gas.time_constant",)


#: Geometry as designers give it: a diameter in place of an area (``A = pi d^2 / 4``),
#: exactly one of each pair in a file.
DIAMETERS = {
    "orifice.diameter": "orifice.area",
    "piston.bore": "piston.area",
    "piston.rod_diameter": "piston.rod_area",
    "floating_piston.diameter": "floating_piston.area",
}
#: Keys that hold an absolute pressure, and so may be given as a gauge pressure
#: (``"100 barg"``, ``"10 MPa gauge"``), the atmosphere added.
ABSOLUTE_PRESSURES = ("gas.pressure", "oil.vapour_pressure")
#: The atmosphere a gauge pressure is taken against where ``oil.atmospheric_pressure`` is not stated.
STANDARD_ATMOSPHERE = 101_325.0

_GAUGE_WORD = re.compile(r"^(?P<value>.*?)\s*(?:\(gauge\)|gauge|\bg)\s*$", re.IGNORECASE)
_GAUGE_SUFFIX = re.compile(r"^(?P<value>.*?\d\s*(?:[kMG]?Pa|bar|psi|mbar|kbar|atm))g\s*$")


def gauge_value(raw) -> str | None:
    """The value of a gauge pressure without its gauge mark (``"100 barg"`` -> ``"100 bar"``,
    ``"10 MPa gauge"`` -> ``"10 MPa"``), or None where ``raw`` is no gauge pressure."""
    if not isinstance(raw, str):
        return None
    text = raw.strip()
    match = _GAUGE_SUFFIX.match(text)
    if match:
        return match.group("value")
    match = _GAUGE_WORD.match(text)
    if match and match.group("value") and re.search(r"[A-Za-z]", match.group("value")) and text != match.group("value"):
        return match.group("value")
    return None


def absolute_from_gauge(key: str, raw, atmosphere: float) -> float:
    """A gauge pressure ``raw`` for ``key`` as the absolute pressure (Pa): its value plus ``atmosphere``."""
    text = gauge_value(raw)
    if text is None:
        raise ParameterError(f"parameter '{key}': {raw!r} is not a gauge pressure", key)
    if key not in ABSOLUTE_PRESSURES:
        raise ParameterError(f"parameter '{key}': a gauge pressure ({raw!r}) means something only where an absolute "
                             f"pressure is meant ({', '.join(ABSOLUTE_PRESSURES)}); this one is a pressure drop", key)
    return to_si(text, "Pa", f"parameter '{key}'") + atmosphere


def area_from_diameter(key: str, raw) -> float:
    d = to_si(raw, "m", f"parameter '{key}'")
    if not d > 0:
        raise ParameterError(f"parameter '{key}': a diameter must be positive, got {human(d, 'm')}", key)
    return math.pi * d * d / 4


def _atmosphere(flat: Mapping[str, Any], model: str) -> float:
    raw = flat.get("oil.atmospheric_pressure")
    return STANDARD_ATMOSPHERE if raw is None else value_of("oil.atmospheric_pressure", raw, model)


def values_of(flat: Mapping[str, Any], model: str, where=lambda key: "", atmosphere: float | None = None) -> dict[str, float]:
    """Every key of a parameter file (or override set) in SI: diameters turned into
    areas (exactly one of each pair), gauge pressures into absolute ones against
    ``atmosphere`` (default: the set's own ``oil.atmospheric_pressure``, else 101325 Pa).
    ``where(key)`` names a key's place for errors."""
    def fail(key: str, exc: ParameterError):
        place = where(key)
        return ParameterError(f"{place}: {exc}" if place else str(exc), key)

    try:
        atm = _atmosphere(flat, model) if atmosphere is None else atmosphere
    except ParameterError as exc:
        raise fail("oil.atmospheric_pressure", exc) from None
    values: dict[str, float] = {}
    for key, raw in flat.items():
        try:
            if key in DIAMETERS:
                target = DIAMETERS[key]
                if target in flat:
                    raise ParameterError(f"give either '{target}' or '{key}', not both (the one follows from the other)", key)
                values[target] = area_from_diameter(key, raw)
            elif gauge_value(raw) is not None and spec_of(key, model).unit == "Pa":
                values[key] = absolute_from_gauge(key, raw, atm)
            else:
                values[key] = value_of(key, raw, model)
        except ParameterError as exc:
            raise fail(key, exc) from None
    return values


def value_of(key: str, raw, model: str) -> float:
    """``raw`` (number, string with unit, or a valve direction) in SI for ``key``."""
    spec = spec_of(key, model)
    if key in MAY_BE_INFINITE and (raw == math.inf or (isinstance(raw, str) and raw.strip().lower() in ("inf", "infinite", "none"))):
        return math.inf
    if key.endswith(".direction") and key.startswith("valve."):
        if not isinstance(raw, str) or raw not in DIRECTIONS:
            raise ParameterError(f"parameter '{key}': must be \"compression\" or \"rebound\", got {raw!r}", key)
        return DIRECTIONS[raw]
    return to_si(raw, spec.unit, f"parameter '{key}'")


#: Keys that take one of a few values, not a continuum: a fit cannot move them.
DISCRETE_KEYS = ("model", "gas.model", "orifice.count")


def check_fittable(key: str, model: str = "extended") -> ParameterInfo:
    """The table row of ``key`` if a fit can vary it (a continuous parameter of
    ``model``); `ParameterError` up front for a discrete one (``gas.model``,
    ``orifice.count``, a valve's direction) or an unknown one."""
    if key in DISCRETE_KEYS or (key.startswith("valve.") and key.endswith(".direction")):
        raise ParameterError(f"parameter '{key}': takes discrete values, so it cannot be fitted; "
                             "fit continuous parameters (areas, coefficients, pressures, volumes, frictions)", key)
    return spec_of(key, model)


def available_units() -> list[str]:
    """Names of the built-in parameter sets."""
    return sorted(BUILT_IN)


class Unit:
    """A hydro-gas unit: its model and its parameters in SI, checked by the core.

    Examples
    --------
    >>> import hydrogas as hg
    >>> unit = hg.load_unit("bmr", overrides={"gas.pressure": "12 MPa"})
    >>> unit["gas.pressure"]
    12000000.0
    >>> round(unit.static_force(0.0) / 1e3, 2)
    -60.33
    """

    def __init__(
        self,
        values: Mapping[str, float],
        *,
        name: str = "custom",
        model: str = "paper",
        gas: str = "polytropic",
        description: str = "",
        source: str | None = None,
    ):
        if model not in MODELS:
            raise ParameterError(f"parameter 'model': unknown model {model!r} (known: {', '.join(MODELS)})", "model")
        check_gas_model(gas)
        for key in values:
            spec_of(key, model)
        self._values = MappingProxyType({k: float(v) for k, v in values.items()})
        self.name = name
        self.model = model
        self.gas = gas
        self.description = description
        self.source = source
        #: What was changed from the loaded set, as given (``{"gas.pressure": "12 MPa"}``): titles and metadata name it.
        self.overrides: dict[str, str] = {}
        self._core = _core.CoreUnit(dict(self._values), model, gas)
        self._gas_values = self._core.gas_values()

    @property
    def values(self) -> Mapping[str, float]:
        """The parameters, SI, under their dotted keys."""
        return self._values

    def __getitem__(self, key: str) -> float:
        spec = spec_of(key, self.model)
        if key in self._gas_values:  # the core's defaults, filled in where it built the charge
            return self._gas_values[key]
        return self._values.get(key, spec.default)

    def __repr__(self) -> str:
        gas = "" if self.gas == "polytropic" else f", gas={self.gas!r}"
        return f"Unit(name={self.name!r}, model={self.model!r}{gas})"

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Unit":
        """A copy with some parameters replaced (values may carry units); the
        keys ``model`` and ``gas.model`` switch the unit's or the gas's model."""
        values = dict(self._values)
        model = overrides.get("model", self.model)
        gas = check_gas_model(overrides.get("gas.model", self.gas))
        given = {k: v for k, v in overrides.items() if k not in ("model", "gas.model")}
        atmosphere = values.get("oil.atmospheric_pressure", STANDARD_ATMOSPHERE)
        if "oil.atmospheric_pressure" in given:
            atmosphere = value_of("oil.atmospheric_pressure", given["oil.atmospheric_pressure"], model)
        values.update(values_of(given, model, atmosphere=atmosphere))
        changed = Unit(values, name=self.name, model=model, gas=gas, description=self.description, source=self.source)
        changed.overrides = {**self.overrides, **{k: (v if isinstance(v, str) else repr(v)) for k, v in overrides.items()}}
        return changed

    def label(self) -> str:
        """``"BMR unit"``, with its overrides where it has some: ``"BMR unit (gas.pressure=12 MPa)"``."""
        changes = ", ".join(f"{k}={v}" for k, v in self.overrides.items())
        return f"{self.name} unit" + (f" ({changes})" if changes else "")

    def stroke(self) -> tuple[float, float]:
        """``(s_min, s_max)``: travel (m, extension positive) before a chamber or the gas empties."""
        return self._core.stroke()

    def static_force(self, displacement):
        """Force (N, tension positive) of the unit held still at ``displacement`` (m),
        which must be finite and inside the stroke (`ExcitationError` otherwise)."""
        import numpy as np

        from .errors import ExcitationError

        try:
            s = np.atleast_1d(np.asarray(displacement, dtype=float))
        except (TypeError, ValueError):
            raise ExcitationError(f"static_force: expected displacements in m, got {displacement!r:.60}") from None
        if s.ndim != 1:
            raise ExcitationError(f"static_force: expected a number or a 1-d array of displacements, got shape {s.shape}")
        lo, hi = self.stroke()
        bad = ~(np.isfinite(s) & (s > lo) & (s < hi))
        if bad.any():
            x = float(s[bad][0])
            raise ExcitationError(f"static_force: displacement {x:.6g} m is {'not finite' if not math.isfinite(x) else 'outside'} "
                                  f"the stroke ({lo * 1e3:.1f} mm to {hi * 1e3:.1f} mm)")
        force = self._core.static_force(np.ascontiguousarray(s))
        return float(force[0]) if np.ndim(displacement) == 0 else force

    def to_toml(self) -> str:
        """The unit as a parameter file (SI values with their units) that `load_unit` reads back,
        written by a TOML writer (tomli-w): any name, description or valve name round-trips."""
        import tomli_w

        doc: dict[str, Any] = {"name": self.name, "model": self.model}
        if self.description:
            doc["description"] = self.description

        def put(path: list[str], value) -> None:
            node = doc
            for part in path[:-1]:
                node = node.setdefault(part, {})
            node[path[-1]] = value

        if self.gas != "polytropic":
            put(["gas", "model"], self.gas)
        names = {v: k for k, v in DIRECTIONS.items()}
        for key, value in self._values.items():
            parts = key_path(key)
            unit = spec_of(key, self.model).unit
            if parts[0] == "valve" and parts[-1] == "direction":
                text = names[value]
            else:
                text = float(value) if unit == "1" or math.isinf(value) else f"{value!r} {unit}"
            put(parts, text)
        return tomli_w.dumps(doc)


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, dotted + "."))
        else:
            flat[dotted] = value
    return flat


def _line_of(text: str, dotted: str) -> int | None:
    """The line (1-based) that sets ``dotted`` in a TOML text, for error messages."""
    table = ""
    head, _, leaf = dotted.rpartition(".")
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        header = re.match(r"^\[([^\]]+)\]", stripped)
        if header:
            table = header.group(1).strip()
            continue
        match = re.match(r"^([A-Za-z0-9_.\-\"]+)\s*=", stripped)
        if match:
            key = match.group(1).replace('"', "")
            full = f"{table}.{key}" if table else key
            if full == dotted or (table == head and key == leaf):
                return number
    return None


def utf8_text(raw: bytes, label: str, advice: str, error: type = ParameterError) -> str:
    """An input file's bytes as text (a byte-order mark, as some editors write, accepted); other
    bytes are one ``error`` naming the file's line and the byte, with ``advice``."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise error(f"{label}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); {advice}") from None


def read_toml(path: Path, label: str, what: str = "parameter file") -> tuple[dict[str, Any], str]:
    """A TOML input file (``what``: a parameter file, a vehicle file) as its table and its
    text; an unreadable, non-UTF-8 or malformed file is one `ParameterError`."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ParameterError(f"{label}: cannot read the {what} ({exc.strerror})") from None
    text = utf8_text(raw, label, f"save the {what} as UTF-8")
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label}: not a valid TOML file ({exc})") from None


def _locate(name: str, relative_to: Path | None = None) -> tuple[Path, str]:
    if name in BUILT_IN:
        return Path(str(resources.files("hydrogas") / "data" / BUILT_IN[name])), f"built-in unit '{name}'"
    path = Path(name)
    if relative_to is not None and not path.is_absolute():
        path = relative_to / path
    if not path.is_file():
        import difflib

        known = ", ".join(available_units())
        near = difflib.get_close_matches(Path(name).name, available_units(), n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        raise ParameterError(f"unit '{name}': neither a built-in unit ({known}) nor a parameter file{hint}")
    return path, str(path)


def _read_set(path: Path, label: str, chain: tuple[Path, ...] = ()) -> tuple[dict, dict, dict]:
    """A parameter file with what it inherits (``base = "bmr"`` or a path, relative to the
    file): ``(flat raw values, metadata, where)``, ``where[key]`` the file and line
    that set it. The file's own keys replace its base's; a diameter replaces its base's area."""
    if path.resolve() in chain:
        names = " -> ".join(str(p) for p in chain + (path,))
        raise ParameterError(f"{label}: 'base' goes round in a circle ({names})", "base")
    data, text = read_toml(path, label)

    def here(key: str) -> str:
        line = _line_of(text, key)
        return f"{label}:{line}" if line else label

    flat = _flatten(data)
    meta = {k: flat.pop(k) for k in METADATA_KEYS if k in flat}
    for key, raw in meta.items():
        if not isinstance(raw, str):
            raise ParameterError(f"{here(key)}: '{key}' must be a string, got {raw!r}", key)
    for alternative, target in DIAMETERS.items():
        if alternative in flat and target in flat:
            raise ParameterError(f"{here(alternative)}: give either '{target}' or '{alternative}', not both "
                                 f"(the one follows from the other; '{target}' is set at {here(target)})", alternative)
    where = {key: here(key) for key in flat}
    where.update({f"meta.{k}": here(k) for k in meta})
    if "base" not in meta:
        return flat, meta, where
    try:
        base_path, base_label = _locate(meta["base"], path.parent)
    except ParameterError as exc:
        raise ParameterError(f"{here('base')}: base {str(exc).removeprefix('unit ')}", "base") from None
    base_flat, base_meta, base_where = _read_set(base_path, base_label, chain + (path.resolve(),))
    for alternative, target in DIAMETERS.items():  # the file's own form of a pair replaces its base's
        if alternative in flat:
            base_flat.pop(target, None)
        if target in flat:
            base_flat.pop(alternative, None)
    merged_meta = {k: v for k, v in base_meta.items() if k in ("model",)}
    merged_meta.update({k: v for k, v in meta.items() if k != "base"})
    merged_meta.setdefault("description", f"based on {base_meta.get('name', meta['base'])}")
    return {**base_flat, **flat}, merged_meta, {**base_where, **where}


def load_unit(unit: "str | Path | Unit" = "bmr", overrides: Mapping[str, Any] | None = None) -> Unit:
    """A unit from a built-in set's name (``"bmr"``) or a TOML file's path, with overrides.

    Every parameter of the model must be given, by the file or by the set it
    names as its ``base`` (a built-in name or a path; the file states only what
    differs). Values may carry units; a diameter may stand for an area
    (`DIAMETERS`) and a gauge pressure for an absolute one (`ABSOLUTE_PRESSURES`).
    Raises `ParameterError` naming the file, line and key of a bad value.
    """
    if isinstance(unit, Unit):
        return unit.with_overrides(overrides or {})
    path, label = _locate(str(unit))
    flat, meta, places = _read_set(path, label)

    def where(key: str) -> str:
        return places.get(key, places.get(f"meta.{key}", label))

    model = meta.get("model", "paper")
    if model not in MODELS:
        raise ParameterError(f"{where('model')}: unknown model {model!r} (known: {', '.join(MODELS)})", "model")
    gas = check_gas_model(flat.pop("gas.model", "polytropic"), where("gas.model"))
    values = values_of(flat, model, where)
    optional = {"gas.polytropic_index"} if gas != "polytropic" else set()
    missing = [k for k in _SPECS if k not in values and k not in optional]
    if missing:
        hint = [next((a for a, t in DIAMETERS.items() if t == k), None) for k in missing]
        named = ", ".join(k + (f" (or {h})" if h else "") for k, h in zip(missing, hint))
        raise ParameterError(f"{label}: missing parameter{'s' if len(missing) > 1 else ''} {named}", missing[0])
    try:
        loaded = Unit(
            values,
            name=meta.get("name", path.stem),
            model=model,
            gas=gas,
            description=meta.get("description", ""),
            source=label,
        )
    except ParameterError as exc:
        raise ParameterError(f"{where(exc.key) if exc.key else label}: {exc}", exc.key) from None
    if overrides:
        try:
            return loaded.with_overrides(overrides)
        except ParameterError as exc:
            raise ParameterError(f"override {exc}", exc.key) from None
    return loaded
