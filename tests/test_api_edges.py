"""The API's edges: what a careless caller passes is refused in one
HydrogasError naming it, never an AttributeError, ValueError from numpy or a NaN."""

import math

import numpy as np
import pytest

import hydrogas as hg
from hydrogas.errors import ExcitationError, HydrogasError


def test_simulate_batch_takes_pairs_as_well_as_sines(bmr):
    pairs = hg.simulate_batch(bmr, [(1.0, 0.01), ("2 Hz", "20 mm")], cycles=1, points_per_cycle=50)
    sines = hg.simulate_batch(bmr, [hg.Sine(1.0, 0.01), hg.Sine(2.0, 0.02)], cycles=1, points_per_cycle=50)
    for a, b in zip(pairs, sines):
        np.testing.assert_array_equal(a.force, b.force)
    with pytest.raises(ExcitationError, match=r"experiments\[0\]"):
        hg.simulate_batch(bmr, [(1.0,)], cycles=1)
    with pytest.raises(ExcitationError, match="experiments"):
        hg.simulate_batch(bmr, hg.Sine(1, 0.01), cycles=1)


def test_cycle_metrics_refuses_what_is_not_a_cycle():
    with pytest.raises(ExcitationError, match="at least 3 samples"):
        hg.cycle_metrics([], [], [], [], [], 1.0, 0.01)
    with pytest.raises(ExcitationError, match="as long as time"):
        hg.cycle_metrics([0, 1, 2], [0, 1], [0, 1, 2], [0, 1, 2], [0, 1, 2], 1.0, 0.01)
    with pytest.raises(ExcitationError, match="frequency"):
        hg.cycle_metrics([0, 1, 2], [0, 1, 2], [0, 1, 2], [0, 1, 2], [0, 1, 2], math.nan, 0.01)


@pytest.mark.parametrize("s", [5.0, -5.0, math.nan, math.inf, [0.0, 1.0]])
def test_static_force_refuses_a_displacement_outside_the_stroke_or_not_finite(bmr, s):
    with pytest.raises(ExcitationError, match="static_force: displacement"):
        bmr.static_force(s)


def test_static_force_inside_the_stroke_is_as_before(bmr):
    lo, hi = bmr.stroke()
    assert bmr.static_force(0.0) == pytest.approx(-50280.176, abs=0.01)
    f = bmr.static_force(np.array([0.9 * lo, 0.9 * hi]))
    assert np.all(np.isfinite(f))


def test_a_nan_anywhere_in_a_run_is_never_output_as_a_valid_result(bmr):
    # What gave NaN with exit 0 (a 1e13 Pa charge) is refused with its bound.
    with pytest.raises(HydrogasError, match="at most 1e9 Pa"):
        hg.load_unit("bmr", overrides={"gas.pressure": 1e13})
