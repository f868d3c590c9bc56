"""The shipped example rig data set: three MTS 793 files of a BMR unit on the
rig, made by the model itself with known parameters so that a fit can be
checked against the truth (see the README's worked example).

Truth: the built-in ``bmr`` unit (discharge coefficient 0.65, gas 10 MPa,
bulk modulus 1.3e9 Pa); recorded with 1 % of the force range as noise, a
displacement sensor reading 0.3 % long, the clock started 0.37 s early.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

POINTS = ((1.0, 0.02), (2.0, 0.03), (3.0, 0.02))


def example_files() -> list[Path]:
    """Paths of the shipped example files."""
    folder = Path(str(resources.files("hydrogas") / "data" / "examples"))
    return sorted(folder.glob("*.dat"))


def write_examples(folder, seed: int = 2026) -> list[Path]:
    """Writes the example files (what was shipped) into ``folder``."""
    from . import load_unit, simulate, write_mts793
    from .experiment import Sine

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    truth = load_unit("bmr")
    paths = []
    for f, a in POINTS:
        r = simulate(truth, Sine(f, a), cycles=4, points_per_cycle=200)
        force = r.force + rng.normal(0.0, 0.01 * np.ptp(r.force), len(r.force))
        path = folder / f"bmr_{f:g}hz_{a * 1e3:g}mm.dat"
        write_mts793(path, r.time + 0.37, 1.003 * r.displacement, force, locale="ENU")
        paths.append(path)
    return paths
