"""Running a unit under an experiment, and the result it gives.

The whole run happens in the compiled core with the GIL released; Python
only wraps the arrays that come back.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from . import _core
from .columns import units
from .errors import ExcitationError, HydrogasError, ParameterError
from .experiment import Sine, Tabulated
from .files import write_atomic
from .metrics import peaks
from .parameters import Unit

#: The CSV column contract (SI units), in order.
COLUMNS = ("time", "displacement", "velocity", "force", "damping_force", "p1", "p2", "p_gas", "x_float")
#: Further traces the result carries (not in the CSV): floating-piston speed,
#: orifice volume flow, and the power dissipated in passages, frictions and end stops.
EXTRA_COLUMNS = ("v_float", "flow", "power_loss")
#: The column a thermal or real gas charge adds to the CSV and the DataFrame.
GAS_TEMPERATURE = "gas_temperature"
#: The traces' units, from the one table of names (`hydrogas.columns`).
UNITS = units(COLUMNS + EXTRA_COLUMNS + (GAS_TEMPERATURE,))

DEFAULT_RTOL, DEFAULT_ATOL = _core.default_tolerances()


@dataclass(frozen=True)
class SolverSettings:
    """Error control and budget of a run (any unit runs with any settings).

    ``atol`` is relative to each state's typical size: the gas pressure for
    the pressures, and for the floating piston's travel and speed what is worth
    that much pressure. The defaults keep the force within about 1e-4 of the
    loop's peak-to-peak force of the converged answer (1.3e-4 at most, measured).
    """

    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    step_budget: int = 2_000_000
    #: The integrator: "rodas4p" (Steinebach's coefficients, the default) or
    #: "rodas4" (Hairer and Wanner's), the same 6-stage Rosenbrock method.
    method: str = "rodas4p"

    def __post_init__(self):
        for name in ("rtol", "atol"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and 0 < v < 1):
                raise ParameterError(f"{name}: must lie in (0, 1), got {v!r}", name)
        if not (isinstance(self.step_budget, int) and self.step_budget >= 1):
            raise ParameterError(f"step_budget: must be a whole number of at least 1, got {self.step_budget!r}")
        known = _core.solver_methods()
        if self.method not in known:
            raise ParameterError(f"method: unknown integrator {self.method!r}; known: {', '.join(known)}", "method")


@dataclass(frozen=True)
class SimulationResult:
    """Traces of one run at its sample times, SI, as named numpy arrays.

    ``time, displacement, velocity, force, damping_force, p1, p2, p_gas,
    x_float`` (the CSV contract) plus ``v_float``, ``flow`` and
    ``power_loss`` (dissipation and the heat a thermal charge gives its wall),
    and ``gas_temperature`` (K) for a thermal or real gas. Displacement,
    velocity and force are positive in extension (tension), as on the rig.
    """

    data: dict
    experiment: Sine
    cycles: int
    points_per_cycle: int
    unit_name: str = ""
    stats: dict = field(default_factory=dict)
    #: Where the run first left the model's validity: ``{"time", "quantity", "value"}``, or None.
    invalid: dict | None = None

    @property
    def valid(self) -> bool:
        """False where an absolute pressure fell below zero or a volume reached zero."""
        return self.invalid is None

    def __getattr__(self, name):
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(name)

    def __len__(self) -> int:
        return len(self.data["time"])

    def cycle(self, k: int) -> "SimulationResult":
        """Cycle ``k`` (0-based; negative counts from the end), closed: ``points_per_cycle + 1`` samples."""
        k = k % self.cycles
        m = self.points_per_cycle
        part = {name: values[k * m : (k + 1) * m + 1] for name, values in self.data.items()}
        return SimulationResult(part, self.experiment, 1, m, self.unit_name, self.stats, self.invalid)

    def last_cycle(self) -> "SimulationResult":
        """The steady cycle the paper reads off a test: the last one."""
        return self.cycle(-1)

    def columns(self) -> tuple[str, ...]:
        """The CSV's columns: the contract, then ``gas_temperature`` where the charge has one."""
        return COLUMNS + ((GAS_TEMPERATURE,) if GAS_TEMPERATURE in self.data else ())

    def to_pandas(self, extra: bool = False):
        """A DataFrame of the CSV columns (and ``v_float``, ``flow``, ``power_loss`` when ``extra``)."""
        import pandas as pd

        names = self.columns() + (EXTRA_COLUMNS if extra else ())
        return pd.DataFrame({name: self.data[name] for name in names})

    def to_csv(self, path: "str | Path") -> None:
        """Writes the CSV contract, whole or not at all (written aside, then renamed)."""
        names = self.columns()
        write_csv_atomic(path, np.column_stack([self.data[c] for c in names]), names)

    def peaks(self) -> dict[str, float]:
        """Peak force in rebound (tension, max) and compression (min), and the damping and velocity peaks."""
        return peaks(self.data["velocity"], self.data["force"], self.data["damping_force"])


def write_csv_atomic(path: "str | Path", table: np.ndarray, header: Sequence[str]) -> None:
    """Writes ``table`` as CSV with ``header``; the file appears whole or not at all."""
    write_atomic(path, lambda tmp: np.savetxt(tmp, table, delimiter=",", header=",".join(header), comments="", fmt="%.10g"))


def _check_counts(cycles: int, points_per_cycle: int) -> None:
    for name, v, least in (("cycles", cycles, 1), ("points_per_cycle", points_per_cycle, 4)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
            raise ExcitationError(f"{name}: must be a whole number of at least {least}, got {v!r}")
    if cycles * points_per_cycle > 50_000_000:
        raise ExcitationError(f"cycles x points_per_cycle = {cycles * points_per_cycle} samples is more than 5e7")


def _settings(solver: SolverSettings | None, rtol: float | None) -> SolverSettings:
    if solver is not None and rtol is not None:
        raise HydrogasError("give either solver= or rtol=, not both")
    return solver if solver is not None else SolverSettings(rtol=rtol if rtol is not None else DEFAULT_RTOL)


def simulate(
    unit: Unit,
    experiment: "Sine | Tabulated",
    cycles: int = 5,
    points_per_cycle: int = 720,
    *,
    rtol: float | None = None,
    solver: SolverSettings | None = None,
    times=None,
) -> SimulationResult:
    """Runs ``unit`` under ``experiment`` from its static equilibrium at the
    motion's first position (mid-stroke for a sine).

    A `Sine` runs ``cycles`` periods sampled ``points_per_cycle`` times each; a
    `Tabulated` motion runs over its own span, sampled at ``times`` (default:
    the table's own times); ``cycles`` and ``points_per_cycle`` do not apply.

    Examples
    --------
    >>> import hydrogas as hg
    >>> res = hg.simulate(hg.load_unit("bmr"), hg.Sine(2.0, 0.025), cycles=5)
    >>> p = res.last_cycle().peaks()
    >>> round(p["peak_force_compression"] / 1e3, 1), round(p["peak_force_rebound"] / 1e3, 1)
    (-57.2, -44.4)
    """
    if isinstance(experiment, Tabulated):
        return _simulate_table(unit, experiment, _settings(solver, rtol), times)
    _check_counts(cycles, points_per_cycle)
    settings = _settings(solver, rtol)
    data = _core.simulate_sine(
        unit._core, experiment.frequency, experiment.amplitude, int(cycles), int(points_per_cycle),
        settings.rtol, settings.atol, settings.step_budget, settings.method,
    )
    return _result(data, experiment, cycles, points_per_cycle, unit)


def _simulate_table(unit: Unit, table: Tabulated, settings: SolverSettings, times) -> SimulationResult:
    t0 = table.time[0]
    sample = table.time if times is None else np.ascontiguousarray(times, dtype=float)
    if sample.ndim != 1 or len(sample) < 2 or np.any(np.diff(sample) <= 0) or not np.all(np.isfinite(sample)):
        raise ExcitationError("times: must be an increasing 1-d array of at least 2 finite times")
    data = _core.simulate_table(
        unit._core, table.time - t0, table.displacement, sample - t0,
        settings.rtol, settings.atol, settings.step_budget, settings.method,
    )
    data["time"] = data["time"] + t0
    return _result(data, table, 1, len(sample) - 1, unit)


def _result(data: dict, experiment: "Sine | Tabulated", cycles: int, points_per_cycle: int, unit: Unit) -> SimulationResult:
    stats = data.pop("stats")
    bad = data.pop("invalid")
    invalid = None if bad is None else {"time": bad[0], "quantity": bad[1], "value": bad[2]}
    return SimulationResult(data, experiment, int(cycles), int(points_per_cycle), unit.name, stats, invalid)


def simulate_batch(
    unit: Unit,
    experiments: Sequence[Sine],
    cycles: int = 5,
    points_per_cycle: int = 720,
    *,
    rtol: float | None = None,
    solver: SolverSettings | None = None,
    errors: str = "raise",
) -> list:
    """Runs every experiment on ``unit`` in parallel over the cores, in the core.

    ``errors="raise"`` raises the first failure (naming its experiment);
    ``errors="return"`` puts the exception in that experiment's place.
    """
    if errors not in ("raise", "return"):
        raise HydrogasError(f"errors: must be 'raise' or 'return', got {errors!r}")
    _check_counts(cycles, points_per_cycle)
    settings = _settings(solver, rtol)
    experiments = list(experiments)
    if not experiments:
        raise ExcitationError("experiments: the list is empty")
    raw = _core.simulate_sine_batch(
        unit._core, [(e.frequency, e.amplitude) for e in experiments], int(cycles), int(points_per_cycle),
        settings.rtol, settings.atol, settings.step_budget, settings.method,
    )
    results = []
    for experiment, item in zip(experiments, raw):
        if isinstance(item, BaseException):
            if errors == "raise":
                item.args = (f"{experiment.label()}: {item.args[0]}",) + item.args[1:]
                raise item
            results.append(item)
            continue
        results.append(_result(item, experiment, cycles, points_per_cycle, unit))
    return results
