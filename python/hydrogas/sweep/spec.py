"""The sweep file (TOML): what varies, how it is sampled, what every design undergoes, what is kept.

.. code-block:: toml

    name = "orifice"
    unit = "bmr"                       # built-in unit or parameter file (relative to this file)
    measures = ["peak_force_rebound", "max(p1-p2)"]

    [set]                              # fixed changes to the base, every design
    "gas.pressure" = "10 MPa"

    [factors]                          # any dotted key of the parameter files
    "orifice.diameter" = { values = ["1 mm", "2 mm", "3 mm"] }
    "orifice.discharge_coefficient" = { range = [0.6, 0.7], levels = 3 }
    "gas.pressure" = { distribution = "normal", mean = "10 MPa", std = "0.2 MPa" }
    "gas.model" = { values = ["polytropic", "thermal"] }

    [design]
    kind = "grid"                      # grid, latin-hypercube, sobol, morris, monte-carlo
    samples = 1000                     # designs (LHS, MC); base samples N (sobol); trajectories (morris)
    seed = 1

    [experiment]
    kind = "plan"                      # plan, sine, frequency-sweep
    frequencies = [1, 2, 3]
    amplitudes = ["25 mm"]

Everything is read and checked here, against the base unit through the
project's parameter machinery (`hydrogas.parameters`): an unknown key (with
its nearest name), a value or range end outside what the parameter may take,
an empty design, an unknown design kind or distribution, zero samples, an
unknown measure. Each is a one-line `ParameterError` naming the file.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..parameters import BUILT_IN, DIAMETERS, STANDARD_ATMOSPHERE, spec_of, values_of
from ..quantities import to_si
from ..simulation import SolverSettings
from .experiments import Experiment, canonical_measure, experiment_from_table, trace_measure

DESIGNS = ("grid", "latin-hypercube", "sobol", "morris", "monte-carlo")
DISTRIBUTIONS = ("uniform", "normal", "log-uniform")
#: Keys whose values are names, not numbers.
CATEGORICAL = ("model", "gas.model")
#: A normal distribution without ``low``/``high`` is cut at this many standard deviations.
NORMAL_CUT = 4.0


#: Keys a sweep takes that are not rows of the parameter table: the parameter files'
#: diameters (`hydrogas.parameters.DIAMETERS`: ``orifice.diameter`` sets ``orifice.area``,
#: one orifice's, ``pi d^2 / 4``), as ``key -> (the parameter it sets, the key's SI unit)``.
ALIASES = {key: (area, "m") for key, area in DIAMETERS.items()}


@lru_cache(maxsize=None)
def _known_key(key: str, model: str) -> bool:
    try:
        spec_of(key, model)
        return True
    except ParameterError:
        return False


@dataclass(frozen=True)
class Factor:
    """One thing that varies: a list of values, a range, or a distribution (SI values)."""

    key: str
    form: str  # "values", "range" or "distribution"
    unit: str = "1"
    values: tuple = ()
    low: float = math.nan
    high: float = math.nan
    levels: int | None = None
    scale: str = "linear"
    distribution: str = ""
    mean: float = math.nan
    std: float = math.nan

    @property
    def categorical(self) -> bool:
        return self.form == "values" and any(isinstance(v, str) for v in self.values)

    def grid(self) -> list:
        """The values a full grid takes."""
        if self.form == "values":
            return list(self.values)
        if self.form == "range":
            if self.scale == "log":
                return [float(v) for v in np.geomspace(self.low, self.high, self.levels)]
            return [float(v) for v in np.linspace(self.low, self.high, self.levels)]
        raise AssertionError("a distribution has no grid")

    def from_unit(self, u: np.ndarray) -> list:
        """Values at quantiles ``u`` in [0, 1] (a sampler's unit hypercube column)."""
        u = np.asarray(u, dtype=float)
        if self.form == "values":
            k = len(self.values)
            index = np.minimum((u * k).astype(int), k - 1)
            return [self.values[i] for i in index]
        if self.form == "range" or self.distribution in ("uniform", "log-uniform"):
            if self.scale == "log" or self.distribution == "log-uniform":
                return list(np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low))))
            return list(self.low + u * (self.high - self.low))
        from scipy.stats import truncnorm

        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        return list(truncnorm.ppf(u, a, b, loc=self.mean, scale=self.std))

    def support(self) -> list:
        """The values that bound what the factor can take (checked against the parameter's limits)."""
        return list(self.values) if self.form == "values" else [self.low, self.high]

    def describe(self) -> dict:
        out = {"key": self.key, "form": self.form}
        if self.form == "values":
            out["values"] = list(self.values)
        elif self.form == "range":
            out.update(low=self.low, high=self.high, levels=self.levels, scale=self.scale)
        else:
            out.update(distribution=self.distribution, low=self.low, high=self.high)
            if self.distribution == "normal":
                out.update(mean=self.mean, std=self.std)
        return out


@dataclass(frozen=True)
class Design:
    kind: str
    samples: int | None = None
    levels: int = 4
    second_order: bool = False
    seed: int = 0


@dataclass(frozen=True)
class Pareto:
    """Two measures, each minimised or maximised, over the designs (a point's value
    reduced over the experiment's points by ``aggregate``)."""

    x: str
    y: str
    sense: tuple[str, str] = ("min", "min")
    aggregate: str = "max"


@dataclass
class SweepSpec:
    name: str
    path: Path | None
    base: str
    fixed: dict[str, Any]
    factors: list[Factor]
    design: Design
    experiment: Experiment
    solver: SolverSettings | None
    measures: tuple[str, ...]
    traces: tuple[str, ...]
    pareto: Pareto | None = None
    curves: dict = field(default_factory=dict)
    chunk: int | None = None
    description: str = ""
    text: str = ""
    raw: dict = field(default_factory=dict)
    #: The measures are checked in `check` (the experiment learns its columns from the base).
    deferred: bool = False

    @property
    def factor_keys(self) -> list[str]:
        return [f.key for f in self.factors]


def _where(path: Path | None) -> str:
    return str(path) if path is not None else "sweep"


def _factor(key: str, raw: Any, where: str, model: str, unit_of=None) -> Factor:
    at = f"{where}: factor '{key}'"
    if unit_of is not None:  # the experiment's own keys (a vehicle's override paths)
        try:
            unit = unit_of(key)
        except ParameterError as exc:
            raise ParameterError(f"{where}: factor {exc}", key) from None
    elif key in CATEGORICAL:
        unit = ""
    elif key in ALIASES and not _known_key(key, model):
        unit = ALIASES[key][1]
    else:
        try:
            unit = spec_of(key, model).unit
        except ParameterError as exc:
            hint = ""
            near = difflib.get_close_matches(key, list(ALIASES) + list(CATEGORICAL), n=1)
            if near and "did you mean" not in str(exc):
                hint = f" (did you mean '{near[0]}'?)"
            raise ParameterError(f"{where}: factor {exc}{hint}", key) from None
    if not isinstance(raw, dict):
        raw = {"values": raw if isinstance(raw, list) else [raw]}
    forms = [f for f in ("values", "range", "distribution") if f in raw]
    if len(forms) != 1:
        raise ParameterError(f"{at}: give one of values = [...], range = [low, high] or distribution = \"...\"", key)
    form = forms[0]
    allowed = {"values": {"values"}, "range": {"range", "levels", "scale"},
               "distribution": {"distribution", "low", "high", "mean", "std"}}[form]
    extra = sorted(set(raw) - allowed)
    if extra:
        raise ParameterError(f"{at}: unknown setting '{extra[0]}' for {form} (settings: {', '.join(sorted(allowed))})", key)

    def si(v, what):
        if unit == "":
            return v
        if unit == "1" and isinstance(v, str) and key.endswith(".direction"):
            return v
        return to_si(v, unit, f"{at} {what}")

    if form == "values":
        values = raw["values"]
        if not isinstance(values, list) or not values:
            raise ParameterError(f"{at}: empty design: the list of values is empty", key)
        if unit == "":
            for v in values:
                if not isinstance(v, str):
                    raise ParameterError(f"{at}: values must be names, got {v!r}", key)
            return Factor(key, "values", unit, tuple(values))
        return Factor(key, "values", unit, tuple(si(v, "value") for v in values))
    if unit == "":
        raise ParameterError(f"{at}: a name-valued key takes values = [...], not a {form}", key)
    if form == "range":
        r = raw["range"]
        if not isinstance(r, list) or len(r) != 2:
            raise ParameterError(f"{at}: range must be [low, high]", key)
        lo, hi = si(r[0], "range"), si(r[1], "range")
        if not lo < hi:
            raise ParameterError(f"{at}: range low {r[0]!r} must be below high {r[1]!r}", key)
        scale = raw.get("scale", "linear")
        if scale not in ("linear", "log"):
            raise ParameterError(f"{at}: scale must be \"linear\" or \"log\", got {scale!r}", key)
        if scale == "log" and lo <= 0:
            raise ParameterError(f"{at}: a log scale needs a positive range", key)
        levels = raw.get("levels")
        if levels is not None and (isinstance(levels, bool) or not isinstance(levels, int) or levels < 1):
            raise ParameterError(f"{at}: levels must be a whole number of at least 1, got {levels!r}", key)
        return Factor(key, "range", unit, low=lo, high=hi, levels=levels, scale=scale)
    dist = raw["distribution"]
    if dist not in DISTRIBUTIONS:
        near = difflib.get_close_matches(str(dist), DISTRIBUTIONS, n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"{at}: unknown distribution {dist!r} (known: {', '.join(DISTRIBUTIONS)}){hint}", key)
    if dist in ("uniform", "log-uniform"):
        if "low" not in raw or "high" not in raw or "mean" in raw or "std" in raw:
            raise ParameterError(f"{at}: a {dist} distribution takes low and high", key)
        lo, hi = si(raw["low"], "low"), si(raw["high"], "high")
        if not lo < hi:
            raise ParameterError(f"{at}: low must be below high", key)
        if dist == "log-uniform" and lo <= 0:
            raise ParameterError(f"{at}: a log-uniform distribution needs a positive low", key)
        return Factor(key, "distribution", unit, low=lo, high=hi, distribution=dist)
    if "mean" not in raw or "std" not in raw:
        raise ParameterError(f"{at}: a normal distribution takes mean and std (and low, high to cut it)", key)
    mean, std = si(raw["mean"], "mean"), si(raw["std"], "std")
    if not std > 0:
        raise ParameterError(f"{at}: std must be positive", key)
    lo = si(raw["low"], "low") if "low" in raw else mean - NORMAL_CUT * std
    hi = si(raw["high"], "high") if "high" in raw else mean + NORMAL_CUT * std
    if not lo < mean < hi:
        raise ParameterError(f"{at}: the mean must lie between low and high", key)
    return Factor(key, "distribution", unit, low=lo, high=hi, distribution="normal", mean=mean, std=std)


def _design(table: Any, where: str) -> Design:
    if not isinstance(table, dict):
        raise ParameterError(f"{where}: [design] is missing (kind = one of {', '.join(DESIGNS)})")
    extra = sorted(set(table) - {"kind", "samples", "levels", "second_order", "seed"})
    if extra:
        raise ParameterError(f"{where}: [design] unknown key '{extra[0]}'")
    kind = table.get("kind")
    if kind not in DESIGNS:
        near = difflib.get_close_matches(str(kind), DESIGNS, n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"{where}: unknown design {kind!r} (known: {', '.join(DESIGNS)}){hint}", "design.kind")
    samples = table.get("samples")
    if kind != "grid":
        if samples is None:
            raise ParameterError(f"{where}: a {kind} design needs samples = N")
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ParameterError(f"{where}: samples must be a whole number of at least 1, got {samples!r}", "design.samples")
        if kind == "sobol" and samples & (samples - 1):
            raise ParameterError(f"{where}: a sobol design's samples (N) must be a power of 2, got {samples}", "design.samples")
    elif samples is not None:
        raise ParameterError(f"{where}: a grid takes no samples (its size is the product of the factors' levels)", "design.samples")
    levels = table.get("levels", 4)
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 2 or levels % 2:
        raise ParameterError(f"{where}: a morris design's levels must be an even whole number of at least 2, got {levels!r}")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"{where}: seed must be a whole number, got {seed!r}")
    second = table.get("second_order", False)
    if not isinstance(second, bool):
        raise ParameterError(f"{where}: second_order must be true or false")
    return Design(kind, samples, levels, second, seed)


def _solver(table: Any, where: str) -> SolverSettings:
    if table is None:
        return SolverSettings()
    if not isinstance(table, dict):
        raise ParameterError(f"{where}: [solver] must be a table")
    extra = sorted(set(table) - {"rtol", "atol", "step_budget", "method"})
    if extra:
        raise ParameterError(f"{where}: [solver] unknown key '{extra[0]}' (keys: rtol, atol, step_budget, method)")
    try:
        return SolverSettings(**table)
    except ParameterError as exc:
        raise ParameterError(f"{where}: [solver] {exc}") from None


def _measure(name: Any, available: tuple[str, ...], where: str) -> str:
    if not isinstance(name, str):
        raise ParameterError(f"{where}: a measure must be a column name, got {name!r}")
    if name in available:
        return name
    try:
        parsed = trace_measure(name)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    if parsed is not None:
        return canonical_measure(name)
    near = difflib.get_close_matches(name, available, n=1)
    hint = f" (did you mean '{near[0]}'?)" if near else " (a column of summary.csv, or max/min/mean/range of a trace such as max(p1-p2))"
    raise ParameterError(f"{where}: unknown measure '{name}'{hint}", "measures")


TOP = {"name", "description", "unit", "vehicle", "measures", "chunk", "set", "factors", "design", "experiment", "solver", "pareto", "curves"}


def parse(text: str, path: Path | None = None) -> SweepSpec:
    """Reads and checks a sweep file's text; ParameterError (one line) on anything wrong."""
    where = _where(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{where}: not a valid TOML file ({exc})") from None
    extra = sorted(set(data) - TOP)
    if extra:
        near = difflib.get_close_matches(extra[0], sorted(TOP), n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        raise ParameterError(f"{where}: unknown key '{extra[0]}'{hint}")
    experiment = experiment_from_table(data.get("experiment", {}), f"{where}: [experiment]")
    ride = experiment.kind == "ride"
    if ride and "unit" in data:
        raise ParameterError(f"{where}: a ride experiment's base is a vehicle (vehicle = ...), not a unit")
    if not ride and "vehicle" in data:
        raise ParameterError(f"{where}: a vehicle is the base of a ride experiment ([experiment] kind = \"ride\")")
    base = data.get("vehicle", "bmr-quarter") if ride else data.get("unit", "bmr")
    if not isinstance(base, str):
        raise ParameterError(f"{where}: {'vehicle' if ride else 'unit'} must be a built-in one's name or a file's path")
    from ..ride.vehicle import BUILT_IN as VEHICLES

    if base not in BUILT_IN and base not in VEHICLES and path is not None and not Path(base).is_absolute():
        base = str((path.parent / base).resolve())
    design = _design(data.get("design"), where)
    # The keys' units come from the base model's table (the extended one if a design may switch to it).
    factors_raw = data.get("factors")
    if not isinstance(factors_raw, dict) or not factors_raw:
        raise ParameterError(f"{where}: empty design: [factors] names no factor")
    # Units of keys from the widest table; whether the base model has a key is the check's to say.
    unit_of = getattr(experiment, "unit_of", None)
    factors = [_factor(k, v, where, "extended", unit_of) for k, v in _flat_factors(factors_raw).items()]
    for f in factors:
        if design.kind == "grid":
            if f.form == "distribution":
                raise ParameterError(f"{where}: factor '{f.key}': a grid takes values or a range with levels, not a distribution", f.key)
            if f.form == "range" and f.levels is None:
                raise ParameterError(f"{where}: factor '{f.key}': a grid needs levels = N for a range", f.key)
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise ParameterError(f"{where}: [set] must be a table of key = value")
    fixed = _flat_factors(fixed)
    clash = sorted(set(fixed) & {f.key for f in factors})
    if clash:
        raise ParameterError(f"{where}: '{clash[0]}' is both set and a factor")
    raw_measures = data.get("measures")
    if raw_measures is not None and (not isinstance(raw_measures, list) or not raw_measures):
        raise ParameterError(f"{where}: measures must be a non-empty list of column names")
    if experiment.measure_names() is None:  # known once the base has run (see `check`)
        measures, traces, pareto = tuple(raw_measures or ()), (), None
    else:
        measures, traces = _measures(raw_measures, experiment, where)
        pareto = _pareto(data.get("pareto"), measures, where)
    curves = data.get("curves", {})
    if not isinstance(curves, dict) or set(curves) - {"x", "curves"}:
        raise ParameterError(f"{where}: [curves] takes x (a point column or factor) and curves (a factor)")
    for k in ("x", "curves"):
        if k in curves and curves[k] not in (*experiment.point_names(), *(f.key for f in factors)):
            raise ParameterError(f"{where}: [curves] {k} = {curves[k]!r} is neither a factor nor a point column")
    chunk = data.get("chunk")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1):
        raise ParameterError(f"{where}: chunk (designs a task) must be a whole number of at least 1")
    return SweepSpec(
        name=str(data.get("name", path.stem if path else "sweep")), path=path, base=base, fixed=fixed,
        factors=factors, design=design, experiment=experiment,
        solver=None if ride and data.get("solver") is None else _solver(data.get("solver"), where),
        measures=measures, traces=traces, pareto=pareto, curves=curves, chunk=chunk,
        description=str(data.get("description", "")), text=text, raw=data,
        deferred=experiment.measure_names() is None,
    )


def _measures(raw_measures, experiment, where: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    available = experiment.point_names() + experiment.measure_names()
    if raw_measures is None:
        measures = experiment.measure_names()
    else:
        measures = tuple(dict.fromkeys(_measure(m, available, where) for m in raw_measures))
    return measures, tuple(m for m in measures if m not in available)


def _flat_factors(table: dict, prefix: str = "") -> dict:
    """Dotted keys from TOML tables (``[factors.gas] pressure = {...}``); a factor's own table stays whole."""
    out = {}
    settings = {"values", "range", "levels", "scale", "distribution", "low", "high", "mean", "std"}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and not (set(v) & settings):
            out.update(_flat_factors(v, key + "."))
        else:
            out[key] = v
    return out


def _pareto(table: Any, measures: tuple[str, ...], where: str) -> Pareto | None:
    if table is None:
        return None
    if not isinstance(table, dict) or "x" not in table or "y" not in table or set(table) - {"x", "y", "sense", "aggregate"}:
        raise ParameterError(f"{where}: [pareto] takes x, y (two measures), sense = [\"min\"|\"max\", ...] and aggregate")
    for k in ("x", "y"):
        if canonical_measure(table[k]) not in measures:
            raise ParameterError(f"{where}: [pareto] {k} = {table[k]!r} is not one of the measures kept")
    sense = tuple(table.get("sense", ["min", "min"]))
    if len(sense) != 2 or any(s not in ("min", "max") for s in sense):
        raise ParameterError(f"{where}: [pareto] sense must be two of \"min\", \"max\"")
    aggregate = table.get("aggregate", "max")
    if aggregate not in ("max", "min", "mean", "absmax"):
        raise ParameterError(f"{where}: [pareto] aggregate must be max, min, mean or absmax")
    return Pareto(canonical_measure(table["x"]), canonical_measure(table["y"]), sense, aggregate)  # type: ignore[arg-type]


def load(path: "str | Path") -> SweepSpec:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the sweep file ({exc.strerror})") from None
    return parse(text, path)


def resolve(values: dict, base_values: dict, model: str) -> dict:
    """A design's values as the unit takes them, through the parameter files' own
    conversion (`hydrogas.parameters.values_of`: SI numbers, a diameter as its area, a
    gauge pressure as absolute); the names of ``model`` and ``gas.model`` as they are."""
    out = {k: v for k, v in values.items() if k in CATEGORICAL}
    rest = {k: v for k, v in values.items() if k not in CATEGORICAL}
    atmosphere = float(base_values.get("oil.atmospheric_pressure", STANDARD_ATMOSPHERE))
    out.update(values_of(rest, "extended", atmosphere=atmosphere))
    return out


def check(spec: SweepSpec):
    """Loads the base and builds it at every end of every factor's range (and every
    listed value) through the parameter machinery: a value outside a parameter's
    limits fails here, before any work. Returns ``(base, fixed changes in SI)``."""
    where = _where(spec.path)
    exp = spec.experiment
    try:
        base = exp.load_base(spec.base)
    except ParameterError as exc:
        raise ParameterError(f"{where}: unit: {exc}", exc.key) from None
    model = getattr(base, "model", "extended")
    values = dict(getattr(base, "values", {}))
    own = getattr(exp, "resolve", None)
    convert = (lambda v, b: own(v, base)) if own else (lambda v, b: resolve(v, b, model))
    try:
        fixed = convert(spec.fixed, values)
        fixed_base = exp.subject(base, fixed)
    except ParameterError as exc:
        raise ParameterError(f"{where}: [set] {exc}", exc.key) from None
    try:
        exp.check(fixed_base, spec.solver)
    except ParameterError as exc:
        raise ParameterError(f"{where}: [solver] {exc}", exc.key) from None
    if spec.deferred:  # the experiment knows its columns now that the base has run
        spec.measures, spec.traces = _measures(spec.raw.get("measures"), exp, where)
        spec.pareto = _pareto(spec.raw.get("pareto"), spec.measures, where)
    for f in spec.factors:
        for v in f.support():
            try:
                exp.subject(base, {**fixed, **convert({f.key: v}, {**values, **fixed})})
            except ParameterError as exc:
                shown = v if isinstance(v, str) else f"{v:g} {f.unit if f.unit != '1' else ''}".rstrip()
                raise ParameterError(f"{where}: factor '{f.key}' at {shown}: {exc}", f.key) from None
    return base, fixed
