"""Shared fixtures: the built-in unit and the independent SciPy model."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import hydrogas as hg  # noqa: E402


@pytest.fixture(scope="session")
def bmr():
    return hg.load_unit("bmr")


@pytest.fixture
def close_figures():
    """Closes every figure a test left open (the plotting tests mark themselves with it)."""
    yield
    import matplotlib.pyplot as plt

    plt.close("all")
