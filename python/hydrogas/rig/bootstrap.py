"""Intervals that hold when a fit's residuals are not white: a block bootstrap
over cycles.

The residuals of one cycle of a rig record are correlated (a model error
repeats with the motion, a rig's noise has colour); across cycles much less.
The bootstrap draws, with replacement, as many blocks (a periodic record's
cycles, a random record's one-second stretches) as the records hold, and
re-estimates the parameters from the blocks drawn. The re-estimate is one
Gauss-Newton step from the solution with the solution's Jacobian (the
linearised bootstrap): each resample costs two small matrix sums, not a new
fit, and for the small steps a resample takes it agrees with a full refit to
first order. The 95 % interval is the 2.5 and 97.5 percentiles of the
resamples.
"""

from __future__ import annotations

import numpy as np


def block_bootstrap(jacobian, residual, blocks, x, resamples: int = 200, seed: int = 0) -> np.ndarray:
    """``resamples`` bootstrap estimates (rows) of the parameters ``x`` that
    minimise ``sum(residual**2)``, from whole blocks (``blocks[i]`` the block of
    residual ``i``) drawn with replacement."""
    J = np.asarray(jacobian, dtype=float)
    r = np.asarray(residual, dtype=float)
    ids, index = np.unique(np.asarray(blocks), return_inverse=True)
    nb, p = len(ids), J.shape[1]
    # Each block's share of the normal equations.
    H = np.zeros((nb, p, p))
    g = np.zeros((nb, p))
    np.add.at(H, index, np.einsum("ij,ik->ijk", J, J))
    np.add.at(g, index, J * r[:, None])
    rng = np.random.default_rng(seed)
    counts = rng.multinomial(nb, np.full(nb, 1.0 / nb), size=int(resamples)).astype(float)
    A = np.einsum("bj,jkl->bkl", counts, H)
    b = counts @ g
    # Damped by a hair of the whole design, for a resample that misses a parameter's blocks.
    A += 1e-9 * np.trace(H.sum(0)) / p * np.eye(p)
    steps = np.linalg.solve(A, -b[..., None])[..., 0]
    return np.asarray(x, dtype=float)[None, :] + steps


def percentile_interval(samples, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    tail = 50.0 * (1.0 - level)
    return np.percentile(samples, tail, axis=0), np.percentile(samples, 100.0 - tail, axis=0)


__all__ = ["block_bootstrap", "percentile_interval"]
