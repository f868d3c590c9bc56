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
from .errors import ExcitationError, HydrogasError, ParameterError
from .experiment import Sine, Tabulated
from .files import write_atomic
from .memory import check_memory
from .metrics import peaks
from .parameters import Unit

#: The CSV column contract (SI units), in order.
COLUMNS = ("time", "displacement", "velocity", "force", "damping_force", "p1", "p2", "p_gas", "x_float")
#: Further traces the result carries (not in the CSV): floating-piston speed,
#: orifice volume flow, and the power dissipated in passages, frictions and end stops.
EXTRA_COLUMNS = ("v_float", "flow", "power_loss")
#: The column a thermal or real gas charge adds to the CSV and the DataFrame.
GAS_TEMPERATURE = "gas_temperature"
UNITS = {
    "time": "s", "displacement": "m", "velocity": "m/s", "force": "N", "damping_force": "N",
    "p1": "Pa", "p2": "Pa", "p_gas": "Pa", "x_float": "m", "v_float": "m/s", "flow": "m^3/s", "power_loss": "W",
    GAS_TEMPERATURE: "K",
}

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
    #: Where the run first left the model's validity: ``{"time", "quantity", "value", "reason"}``, or None.
    invalid: dict | None = None
    #: The index of the first cycle ``data`` holds (a run that kept only its last cycles).
    first_cycle: int = 0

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
        return SimulationResult(part, self.experiment, 1, m, self.unit_name, self.stats, self.invalid, self.first_cycle + k)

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
        raise ExcitationError(f"cycles x points_per_cycle = {cycles * points_per_cycle:.3g} samples is more than 5e7")


def _check_keep(keep_cycles, cycles: int) -> int:
    """The number of last cycles a run records (all of them for None)."""
    if keep_cycles is None:
        return cycles
    if isinstance(keep_cycles, bool) or not isinstance(keep_cycles, (int, np.integer)) or keep_cycles < 1:
        raise ExcitationError(f"keep_cycles: must be a whole number of at least 1, or None for all, got {keep_cycles!r}")
    return min(int(keep_cycles), cycles)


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
    keep_cycles: int | None = None,
) -> SimulationResult:
    """Runs ``unit`` under ``experiment`` from its static equilibrium at the
    motion's first position (mid-stroke for a sine).

    A `Sine` runs ``cycles`` periods sampled ``points_per_cycle`` times each; a
    `Tabulated` motion runs over its own span, sampled at ``times`` (default:
    the table's own times); ``cycles`` and ``points_per_cycle`` do not apply.
    ``keep_cycles`` records only the last so many cycles of a sine (the run
    watches every sample still); the memory the run needs is estimated first
    and a run past the limit refused (`hydrogas.memory`).

    Examples
    --------
    >>> import hydrogas as hg
    >>> res = hg.simulate(hg.load_unit("bmr"), hg.Sine(2.0, 0.025), cycles=5)
    >>> p = res.last_cycle().peaks()
    >>> round(p["force_compression"] / 1e3, 1), round(p["force_rebound"] / 1e3, 1)
    (-57.2, -44.4)
    """
    if isinstance(experiment, Tabulated):
        return _simulate_table(unit, experiment, _settings(solver, rtol), times)
    _check_counts(cycles, points_per_cycle)
    kept = _check_keep(keep_cycles, cycles)
    settings = _settings(solver, rtol)
    check_memory(run_bytes(cycles, points_per_cycle, kept), "the run")
    data = _core.simulate_sine(
        unit._core, experiment.frequency, experiment.amplitude, int(cycles), int(points_per_cycle),
        settings.rtol, settings.atol, settings.step_budget, settings.method, None if kept == cycles else kept,
    )
    return _result(data, experiment, kept, points_per_cycle, unit, cycles - kept)


def run_bytes(cycles: int, points_per_cycle: int, kept: int | None = None, points: int = 1, at_once: int = 1) -> int:
    """Bytes a sine run (or ``points`` of them, ``at_once`` in flight) holds at
    its peak: the sample times of every sample, the traces and the rig's motion
    of each kept one in the core, and the copy a CSV or DataFrame makes."""
    kept = cycles if kept is None else kept
    samples, recorded = cycles * points_per_cycle + 1, kept * points_per_cycle + 1
    core = 8 * samples + (13 * 8 + 24) * recorded
    return at_once * core + points * recorded * 14 * 8 + recorded * 10 * 8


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


def _reason(invalid: dict) -> str:
    """The sentence a report and a message give for an invalid run."""
    if invalid["quantity"] == "oil_mass":
        return (f"the paper model's oil mass drifted: by t = {invalid['time']:.4g} s the oil it gained or lost had moved "
                "the loop by more than 1 % of its peak-to-peak force, and more with every cycle (its equations do not "
                "conserve oil mass, docs/physics.md section 6); the extended model conserves it (--unit bmr-extended)")
    what = {"p1": "the rebound-chamber pressure", "p2": "the compression-chamber pressure"}.get(invalid["quantity"])
    if what:
        return f"{what} fell below zero absolute at t = {invalid['time']:.4g} s"
    return f"the {invalid['quantity'].replace('_', ' ')} reached zero at t = {invalid['time']:.4g} s"


def _result(data: dict, experiment: "Sine | Tabulated", cycles: int, points_per_cycle: int, unit: Unit, first_cycle: int = 0) -> SimulationResult:
    stats = data.pop("stats")
    bad = data.pop("invalid")
    invalid = None if bad is None else {"time": bad[0], "quantity": bad[1], "value": bad[2]}
    if invalid:
        invalid["reason"] = _reason(invalid)
    return SimulationResult(data, experiment, int(cycles), int(points_per_cycle), unit.name, stats, invalid, first_cycle)


def simulate_batch(
    unit: Unit,
    experiments: Sequence[Sine],
    cycles: int = 5,
    points_per_cycle: int = 720,
    *,
    rtol: float | None = None,
    solver: SolverSettings | None = None,
    errors: str = "raise",
    keep_cycles: int | None = None,
) -> list:
    """Runs every experiment on ``unit`` in parallel over the cores, in the core.

    An experiment is a `Sine` or a ``(frequency, amplitude)`` pair (values may
    carry units). ``errors="raise"`` raises the first failure (naming its
    experiment); ``errors="return"`` puts the exception in that experiment's
    place. ``keep_cycles`` records only each run's last so many cycles.
    """
    import os

    if errors not in ("raise", "return"):
        raise HydrogasError(f"errors: must be 'raise' or 'return', got {errors!r}")
    _check_counts(cycles, points_per_cycle)
    kept = _check_keep(keep_cycles, cycles)
    settings = _settings(solver, rtol)
    if isinstance(experiments, (str, bytes, Sine)) or not hasattr(experiments, "__iter__"):
        raise ExcitationError(f"experiments: expected a list of Sine or (frequency, amplitude) pairs, got {type(experiments).__name__}")
    experiments = [_as_sine(e, i) for i, e in enumerate(experiments)]
    if not experiments:
        raise ExcitationError("experiments: the list is empty")
    check_memory(run_bytes(cycles, points_per_cycle, kept, len(experiments), min(len(experiments), os.cpu_count() or 1)), "the batch")
    raw = _core.simulate_sine_batch(
        unit._core, [(e.frequency, e.amplitude) for e in experiments], int(cycles), int(points_per_cycle),
        settings.rtol, settings.atol, settings.step_budget, settings.method, None if kept == cycles else kept,
    )
    results = []
    for experiment, item in zip(experiments, raw):
        if isinstance(item, BaseException):
            if errors == "raise":
                item.args = (f"{experiment.label()}: {item.args[0]}",) + item.args[1:]
                raise item
            results.append(item)
            continue
        results.append(_result(item, experiment, kept, points_per_cycle, unit, cycles - kept))
    return results


def _as_sine(e, i: int) -> Sine:
    if isinstance(e, Sine):
        return e
    if isinstance(e, (tuple, list)) and len(e) == 2:
        return Sine(*e)
    raise ExcitationError(f"experiments[{i}]: expected a Sine or a (frequency, amplitude) pair, got {e!r:.60}")
