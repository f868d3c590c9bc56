"""The samplers behind the designs: sizes, seeds and the properties that define each."""

import itertools

import numpy as np
import pytest

from hydrogas.sweep import designs, spec as specmod

FACTORS = """
[factors]
"gas.pressure" = { range = ["9 MPa", "11 MPa"], levels = 3 }
"orifice.discharge_coefficient" = { values = [0.6, 0.65] }
"gas.model" = { values = ["polytropic", "thermal"] }
"""
SAMPLED = """
[factors]
"gas.pressure" = { range = ["9 MPa", "11 MPa"] }
"orifice.discharge_coefficient" = { distribution = "uniform", low = 0.6, high = 0.7 }
"gas.volume" = { distribution = "log-uniform", low = "1 L", high = "2 L" }
"""


def make(design: str, factors: str = SAMPLED):
    return specmod.parse(factors + "\n[design]\n" + design + '\n[experiment]\nkind = "sine"\n')


def test_a_grid_is_every_combination_in_order():
    s = make('kind = "grid"', FACTORS)
    d = designs.generate(s)
    expected = list(itertools.product([9e6, 10e6, 11e6], [0.6, 0.65], ["polytropic", "thermal"]))
    assert [tuple(v.values()) for v in d.values] == expected
    assert designs.count(s) == len(d) == 12 and d.unit is None


def test_a_latin_hypercube_has_one_design_in_every_stratum_of_every_factor():
    n = 50
    s = make(f'kind = "latin-hypercube"\nsamples = {n}\nseed = 3')
    d = designs.generate(s)
    assert len(d) == n
    for j in range(3):
        strata = np.floor(d.unit[:, j] * n).astype(int)
        assert sorted(strata) == list(range(n))
    p = np.array([v["gas.pressure"] for v in d.values])
    assert np.allclose(p, 9e6 + d.unit[:, 0] * 2e6)
    vol = np.array([v["gas.volume"] for v in d.values])
    assert np.allclose(np.log(vol), np.log(1e-3) + d.unit[:, 2] * np.log(2))


@pytest.mark.parametrize("kind", ["latin-hypercube", "monte-carlo", "sobol", "morris"])
def test_a_seed_fixes_the_designs_and_another_seed_changes_them(kind):
    a = designs.generate(make(f'kind = "{kind}"\nsamples = 8\nseed = 1')).values
    b = designs.generate(make(f'kind = "{kind}"\nsamples = 8\nseed = 1')).values
    c = designs.generate(make(f'kind = "{kind}"\nsamples = 8\nseed = 2')).values
    assert a == b and a != c


def test_saltelli_and_morris_sizes():
    k = 3
    assert len(designs.generate(make('kind = "sobol"\nsamples = 16'))) == 16 * (k + 2)
    assert len(designs.generate(make('kind = "sobol"\nsamples = 16\nsecond_order = true'))) == 16 * (2 * k + 2)
    m = designs.generate(make('kind = "morris"\nsamples = 5\nlevels = 4'))
    assert len(m) == 5 * (k + 1)
    # Morris: consecutive designs of a trajectory differ in exactly one factor, by the grid's jump.
    for t in range(5):
        block = m.unit[t * (k + 1) : (t + 1) * (k + 1)]
        steps = np.abs(np.diff(block, axis=0))
        assert ((steps > 1e-12).sum(axis=1) == 1).all()
        assert np.allclose(steps[steps > 1e-12], 4 / (2 * 3))


def test_monte_carlo_draws_follow_the_distribution():
    from scipy import stats

    s = make('kind = "monte-carlo"\nsamples = 4000\nseed = 7')
    cd = np.array([v["orifice.discharge_coefficient"] for v in designs.generate(s).values])
    assert stats.kstest(cd, stats.uniform(0.6, 0.1).cdf).pvalue > 1e-3
