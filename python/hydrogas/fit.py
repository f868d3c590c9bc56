"""Identifying a unit's parameters from rig records: bounded nonlinear least
squares (SciPy's ``least_squares``) on the force over every record's steady
cycles at once, with 95 % confidence intervals and the correlation matrix
from the Jacobian at the solution.

The displacement sensor's scale is estimated with the unit's parameters (one
scale for all records, as from one sensor): a rig whose displacement reads
0.3 % long would otherwise bias every parameter the spring touches.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .compare import steady_window
from .errors import HydrogasError, ParameterError
from .experiment import Tabulated
from .parameters import Unit, check_fittable, spec_of, value_of
from .rigdata import RigRecord
from .simulation import SolverSettings, simulate

#: |correlation| above which two estimates are reported as not separately identifiable.
COLLINEAR = 0.95
SCALE_KEY = "rig.displacement_scale"


@dataclass(frozen=True)
class Estimate:
    key: str
    initial: float
    value: float
    low: float
    high: float

    @property
    def half_width(self) -> float:
        return 0.5 * (self.high - self.low)


@dataclass
class FitResult:
    """Estimates (with their 95 % intervals), the correlation matrix (parameters
    and sensor scale, in that order), the fitted unit, and the RMS force errors
    before and after, per record."""

    estimates: list[Estimate]
    correlation: np.ndarray
    unit: Unit
    rms_before: list[float]
    rms_after: list[float]
    evaluations: int
    warnings: list[str]

    def estimate(self, key: str) -> Estimate:
        return next(e for e in self.estimates if e.key == key)


def _parse_bounds(keys: Sequence[str], bounds: Mapping[str, tuple] | None, unit: Unit) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = [], []
    for key in keys:
        spec = spec_of(key, unit.model)
        if bounds and key in bounds:
            a, b = (value_of(key, v, unit.model) for v in bounds[key])
        else:
            # A factor of three either way, inside what the parameter may take
            # (a discharge coefficient of 0.6 goes to 1, not 1.8).
            a, b = unit[key] / 3.0, min(unit[key] * 3.0, spec.upper)
        if not (a < unit[key] <= b):
            raise ParameterError(f"bounds of '{key}': {a:g} to {b:g} {spec.unit} must enclose the starting value {unit[key]:g}", key)
        lo.append(a)
        hi.append(b)
    return np.array(lo), np.array(hi)


def fit(
    unit: Unit,
    records: Sequence[RigRecord],
    params: Sequence[str],
    *,
    bounds: Mapping[str, tuple] | None = None,
    loss: str = "linear",
    skip_cycles: float = 1.0,
    fit_sensor_scale: bool = True,
    solver: SolverSettings | None = None,
    progress: Callable[[int], None] | None = None,
) -> FitResult:
    """Fits ``params`` (dotted keys) of ``unit`` to all ``records`` jointly."""
    if not params:
        raise ParameterError("params: name at least one parameter to fit")
    if len(set(params)) != len(params):
        raise ParameterError("params: a parameter is named twice")
    if loss not in ("linear", "soft_l1", "huber", "cauchy", "arctan"):
        raise ParameterError(f"loss: {loss!r} is not one of linear, soft_l1, huber, cauchy, arctan")
    if not records:
        raise HydrogasError("fit: no rig record given")
    for key in params:
        check_fittable(key, unit.model)  # discrete keys (gas.model, orifice.count) refused up front
    lo, hi = _parse_bounds(params, bounds, unit)
    x0 = np.array([unit[k] for k in params])
    windows = [steady_window(r, skip_cycles=skip_cycles) for r in records]
    masks = [(r.time >= w[0] - 1e-12) & (r.time <= w[1] + 1e-12) for r, w in zip(records, windows)]
    spans = [float(np.ptp(r.force[m])) or 1.0 for r, m in zip(records, masks)]
    n_extra = 1 if fit_sensor_scale else 0
    # The Jacobian is taken by finite differences of whole simulations: their own
    # error must sit far below the differences' steps.
    solver = solver or SolverSettings(rtol=1e-8, atol=1e-10)
    pool = ThreadPoolExecutor(max_workers=os.cpu_count() or 1)
    calls = {"n": 0}

    def unit_at(x):
        return unit.with_overrides(dict(zip(params, x[: len(params)] * x0)))

    def residuals(x):
        trial = unit_at(x)
        scale = x[-1] if fit_sensor_scale else 1.0

        def one(i):
            r = records[i]
            res = simulate(trial, Tabulated(r.time, r.displacement / scale), times=r.time, solver=solver)
            return (res.force[masks[i]] - r.force[masks[i]]) / spans[i]

        calls["n"] += 1
        if progress:
            progress(calls["n"])
        return np.concatenate(list(pool.map(one, range(len(records)))))

    # Work in the parameters' ratios to their starting values: all of order one.
    start = np.concatenate([np.ones(len(params)), np.ones(n_extra)])
    lower = np.concatenate([lo / x0, [0.9] * n_extra])
    upper = np.concatenate([hi / x0, [1.1] * n_extra])
    try:
        before = residuals(start)
        sol = _least_squares(residuals, start, lower, upper, loss)
    except HydrogasError as exc:
        raise HydrogasError(f"fit: a simulation failed on the way ({exc})") from None
    finally:
        pool.shutdown(wait=False)
    after = sol.fun
    m, p = len(after), len(start)
    dof = max(m - p, 1)
    sigma2 = float(np.sum(after**2)) / dof
    jac = sol.jac
    cov = sigma2 * np.linalg.pinv(jac.T @ jac)
    sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr = np.nan_to_num(corr, nan=0.0)
    keys = list(params) + ([SCALE_KEY] if fit_sensor_scale else [])
    scale = np.concatenate([x0, np.ones(n_extra)])
    estimates = [Estimate(k, float(scale[i]), float(sol.x[i] * scale[i]), float((sol.x[i] - 1.96 * sd[i]) * scale[i]),
                          float((sol.x[i] + 1.96 * sd[i]) * scale[i])) for i, k in enumerate(keys)]
    warnings = []
    for i, k in enumerate(keys):
        for side, edge in (("lower", lower[i]), ("upper", upper[i])):
            if abs(sol.x[i] - edge) <= 1e-6 * abs(edge):
                warnings.append(f"'{k}' stopped at its {side} bound ({edge * scale[i]:.6g}): the best value may lie "
                                "beyond it; widen its bounds (its interval assumes it does not)")
    for i in range(p):
        for j in range(i + 1, p):
            if abs(corr[i, j]) > COLLINEAR:
                warnings.append(f"'{keys[i]}' and '{keys[j]}' cannot be told apart from these records "
                                f"(correlation {corr[i, j]:+.3f}): fit one of them, hold the other")
    fitted = unit_at(sol.x)
    split = np.cumsum([int(mk.sum()) for mk in masks])[:-1]
    rms = lambda r: [float(np.sqrt(np.mean(part**2))) for part in np.split(r, split)]
    return FitResult(estimates, corr, fitted, rms(before), rms(after), calls["n"], warnings)


def _least_squares(fun, x0, lower, upper, loss):
    from scipy.optimize import least_squares

    # f_scale: residuals are forces over each record's range; a robust loss starts
    # to discount them past 3 % of it.
    return least_squares(fun, x0, bounds=(lower, upper), loss=loss, f_scale=0.03, x_scale="jac",
                         diff_step=1e-4, xtol=1e-8, ftol=1e-8, gtol=1e-8, max_nfev=60)


__all__ = ["COLLINEAR", "Estimate", "FitResult", "fit"]
