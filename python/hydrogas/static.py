"""The gas spring: the unit's force held still at each displacement."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .parameters import Unit


@dataclass(frozen=True)
class StaticCurve:
    """Static force-deflection curve (docs/physics.md section 5, the paper's Figs. 1-2).

    ``displacement`` (m, extension positive), ``force`` (N, tension positive),
    ``stiffness`` = dF/ds (N/m, positive for a spring) and ``energy`` (J),
    the work done on the unit from mid-stroke to each displacement.
    """

    displacement: np.ndarray
    force: np.ndarray
    stiffness: np.ndarray
    energy: np.ndarray


def static_curve(unit: Unit, displacement=None) -> StaticCurve:
    """The static curve of ``unit`` at ``displacement`` (default: +-50 mm, 201 points).

    Held still, both chambers share one pressure and the oil is compressed by
    it; the core solves that equilibrium at each point.

    Examples
    --------
    >>> import hydrogas as hg
    >>> c = hg.static_curve(hg.load_unit("bmr"), [0.0])
    >>> round(c.force[0])
    -50280
    """
    s = np.linspace(-0.05, 0.05, 201) if displacement is None else np.asarray(displacement, dtype=float)
    s = np.atleast_1d(s)
    force = unit.static_force(s)
    # dF/ds and the work from s = 0 on a fine grid of their own, sampled at s.
    h = 1e-6
    stiffness = (unit.static_force(s + h) - unit.static_force(s - h)) / (2 * h)
    energy = np.array([_work_from_mid_stroke(unit, x) for x in s])
    return StaticCurve(s, force, stiffness, energy)


def _work_from_mid_stroke(unit: Unit, s: float, n: int = 400) -> float:
    """Work done on the unit moving it from 0 to ``s``: ``int F_c dZ``, ``F_c = -force``, ``Z = -s``."""
    if s == 0:
        return 0.0
    grid = np.linspace(0.0, s, n + 1)
    compressive = -unit.static_force(grid)
    return float(np.trapezoid(compressive, -grid))
