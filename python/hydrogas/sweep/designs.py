"""The designs of a sweep: the factors' values, one row a design.

Samplers are the libraries' (seeded): a full grid (every combination), a Latin
hypercube (`scipy.stats.qmc.LatinHypercube`), Sobol/Saltelli
(`SALib.sample.sobol`, for Sobol indices), Morris trajectories
(`SALib.sample.morris`) and plain Monte Carlo (`numpy.random.default_rng`).
Samplers draw in the unit hypercube; each factor maps its column onto its
values (`Factor.from_unit`: a range, a distribution's quantiles, or a pick
among listed values), and the unit-cube matrix is kept for the analysis.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .spec import SweepSpec


@dataclass
class Designs:
    """``values``: one dict a design (factor key -> value); ``unit``: the sampler's
    unit-hypercube matrix (None for a grid); ``problem``: SALib's problem."""

    values: list[dict]
    unit: np.ndarray | None
    problem: dict

    def __len__(self) -> int:
        return len(self.values)


def problem_of(spec: SweepSpec) -> dict:
    """SALib's problem over the unit hypercube (every factor mapped from [0, 1])."""
    return {"num_vars": len(spec.factors), "names": spec.factor_keys, "bounds": [[0.0, 1.0]] * len(spec.factors)}


def count(spec: SweepSpec) -> int:
    """How many designs ``spec`` has (without drawing them)."""
    d, k = spec.design, len(spec.factors)
    if d.kind == "grid":
        return int(np.prod([len(f.grid()) for f in spec.factors]))
    if d.kind == "sobol":
        return d.samples * ((2 * k + 2) if d.second_order else (k + 2))
    if d.kind == "morris":
        return d.samples * (k + 1)
    return d.samples


def generate(spec: SweepSpec) -> Designs:
    d = spec.design
    factors = spec.factors
    k = len(factors)
    problem = problem_of(spec)
    if d.kind == "grid":
        combos = itertools.product(*(f.grid() for f in factors))
        return Designs([dict(zip(spec.factor_keys, c)) for c in combos], None, problem)
    if d.kind == "latin-hypercube":
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=k, seed=np.random.default_rng(d.seed)).random(d.samples)
    elif d.kind == "monte-carlo":
        u = np.random.default_rng(d.seed).random((d.samples, k))
    elif d.kind == "sobol":
        if k < 2:
            raise ParameterError("a sobol design needs at least 2 factors")
        from SALib.sample import sobol

        u = sobol.sample(problem, d.samples, calc_second_order=d.second_order, seed=d.seed)
    elif d.kind == "morris":
        from SALib.sample import morris

        u = morris.sample(problem, d.samples, num_levels=d.levels, seed=d.seed)
    else:  # spec.parse refuses any other
        raise ParameterError(f"unknown design {d.kind!r}")
    columns = [f.from_unit(u[:, j]) for j, f in enumerate(factors)]
    values = [{f.key: _plain(columns[j][i]) for j, f in enumerate(factors)} for i in range(len(u))]
    return Designs(values, np.asarray(u, dtype=float), problem)


def _plain(v):
    return v if isinstance(v, str) else float(v)
