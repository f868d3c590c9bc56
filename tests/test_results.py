"""The result object, batches and the doctests of the package."""

import doctest

import numpy as np
import pytest

import hydrogas as hg


def test_last_cycle_is_one_closed_period(bmr):
    res = hg.simulate(bmr, hg.Sine(2.0, 0.025), cycles=4, points_per_cycle=100)
    assert len(res) == 401
    last = res.last_cycle()
    assert len(last) == 101
    assert last.time[0] == pytest.approx(1.5) and last.time[-1] == pytest.approx(2.0)
    assert last.displacement[0] == pytest.approx(last.displacement[-1], abs=1e-12)
    df = last.to_pandas()
    assert tuple(df.columns) == hg.COLUMNS
    assert np.array_equal(df["force"].to_numpy(), last.force)


def test_csv_header_is_the_column_contract(tmp_path, bmr):
    res = hg.simulate(bmr, hg.Sine(1.0, 0.01), cycles=1, points_per_cycle=36)
    path = tmp_path / "out.csv"
    res.to_csv(path)
    lines = [line for line in path.read_text().splitlines() if not line.startswith("# ")]
    assert lines[0] == "time,displacement,velocity,force,damping_force,p1,p2,p_gas,x_float"
    table = np.loadtxt(lines[1:], delimiter=",")
    assert table.shape == (37, 9)
    np.testing.assert_allclose(table[:, 3], res.force, rtol=1e-9)


def test_the_batch_equals_the_single_runs(bmr):
    sines = [hg.Sine(1.0, 0.01), hg.Sine(5.0, 0.05), hg.Sine(3.0, 0.02)]
    batch = hg.simulate_batch(bmr, sines, cycles=2, points_per_cycle=60)
    for sine, res in zip(sines, batch):
        single = hg.simulate(bmr, sine, cycles=2, points_per_cycle=60)
        assert np.array_equal(single.force, res.force)
        assert res.experiment == sine


def test_a_failing_point_of_a_batch_is_named_or_returned(bmr):
    sines = [hg.Sine(1.0, 0.01), hg.Sine(1.0, 0.3)]
    with pytest.raises(hg.ExcitationError, match="1 Hz / 300 mm"):
        hg.simulate_batch(bmr, sines, cycles=1, points_per_cycle=20)
    out = hg.simulate_batch(bmr, sines, cycles=1, points_per_cycle=20, errors="return")
    assert isinstance(out[0], hg.SimulationResult) and isinstance(out[1], hg.ExcitationError)


def test_damping_force_is_force_minus_the_static_curve(bmr):
    res = hg.simulate(bmr, hg.Sine(3.0, 0.03), cycles=2, points_per_cycle=50)
    np.testing.assert_allclose(res.damping_force, res.force - hg.static_curve(bmr, res.displacement).force, atol=1e-6)


@pytest.mark.parametrize("module", ["hydrogas", "hydrogas.parameters", "hydrogas.experiment", "hydrogas.simulation", "hydrogas.static", "hydrogas.plot"])
def test_docstring_examples_run(module):
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0 or module == "hydrogas.experiment"
