"""Sweep files: what they may say, and the one-line errors of what they may not (before any work)."""

import math
import subprocess
import sys

import numpy as np
import pytest

import hydrogas as hg
from hydrogas.sweep import spec as specmod
from hydrogas.sweep.experiments import summary_columns

GOOD = """
unit = "bmr"
measures = ["peak_force_rebound"]
[factors]
"gas.pressure" = { range = ["9 MPa", "11 MPa"], levels = 3 }
[design]
kind = "grid"
[experiment]
kind = "sine"
frequency = "2 Hz"
amplitude = "25 mm"
cycles = 2
points_per_cycle = 60
"""


def sweep_file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", "sweep", *map(str, args)], capture_output=True, text=True)


def test_values_ranges_and_units_are_read_in_si():
    s = specmod.parse(GOOD)
    (f,) = s.factors
    assert (f.low, f.high) == (9e6, 11e6)
    assert f.grid() == [9e6, 10e6, 11e6]
    assert s.measures == ("peak_force_rebound",)


def test_every_summary_column_of_the_test_plan_is_a_measure(bmr):
    """The sweep takes the test plan's own column names, whatever they are today."""
    plan = hg.run_test_plan(bmr, hg.TestPlan([2.0], [0.02], cycles=2, points_per_cycle=40))
    assert tuple(plan.summary.columns) == summary_columns()
    text = GOOD.replace('measures = ["peak_force_rebound"]', f"measures = {list(plan.summary.columns[2:])!r}".replace("'", '"'))
    assert specmod.parse(text).measures == tuple(plan.summary.columns[2:])


def test_distributions_map_quantiles_onto_their_laws():
    from scipy import stats

    u = np.array([0.1, 0.5, 0.9])
    normal = specmod._factor("gas.pressure", {"distribution": "normal", "mean": "10 MPa", "std": "0.5 MPa"}, "t", "paper")
    cut = stats.norm.cdf(-specmod.NORMAL_CUT)  # cut at 4 sigma: the quantiles of the truncated law
    expected = stats.norm.ppf(cut + u * (1 - 2 * cut), 10e6, 0.5e6)
    assert np.allclose(normal.from_unit(u), expected, rtol=1e-12)
    logu = specmod._factor("orifice.area", {"distribution": "log-uniform", "low": 1e-6, "high": 1e-4}, "t", "paper")
    assert np.allclose(logu.from_unit(u), 10 ** (-6 + 2 * u), rtol=1e-12)
    cat = specmod._factor("gas.model", {"values": ["polytropic", "thermal", "real"]}, "t", "paper")
    assert cat.categorical and cat.from_unit(np.array([0.0, 0.34, 0.99])) == ["polytropic", "thermal", "real"]


def test_orifice_diameter_sets_the_area_of_a_round_orifice():
    s = hg.Sweep.from_text(GOOD.replace('"gas.pressure" = { range = ["9 MPa", "11 MPa"], levels = 3 }', '"orifice.diameter" = { values = ["3 mm"] }'))
    key = "orifice.area" if "orifice.area" in s.overrides[0] else "orifice.diameter"
    if key == "orifice.area":  # the parameter files do not know the diameter: the sweep's alias
        assert s.overrides[0]["orifice.area"] == pytest.approx(math.pi * 0.003**2 / 4, rel=1e-15)
    else:
        assert s.overrides[0]["orifice.diameter"] == 0.003


@pytest.mark.parametrize(
    "change, says",
    [
        (('"gas.pressure" =', '"gas.presure" ='), "did you mean 'gas.pressure'"),
        (('levels = 3 }', 'levels = 3 }\n"orifice.discharge_coefficient" = { range = [0.6, 1.2], levels = 2 }'),
         "factor 'orifice.discharge_coefficient' at 1.2: parameter 'orifice.discharge_coefficient': must lie in (0, 1]"),
        (('kind = "grid"', 'kind = "latin-hypercube"\nsamples = 0'), "samples must be a whole number of at least 1"),
        (('kind = "grid"', 'kind = "latin"'), "unknown design 'latin'"),
        (('{ range = ["9 MPa", "11 MPa"], levels = 3 }', '{ distribution = "gaussian", mean = "10 MPa", std = "1 MPa" }'),
         "unknown distribution 'gaussian'"),
        (('{ range = ["9 MPa", "11 MPa"], levels = 3 }', '{ values = [] }'), "empty design"),
        (('"gas.pressure" = { range = ["9 MPa", "11 MPa"], levels = 3 }', ''), "empty design"),
        (('{ range = ["9 MPa", "11 MPa"], levels = 3 }', '{ range = ["9 MPa", "11 MPa"] }'), "a grid needs levels"),
        (('["peak_force_rebound"]', '["peak_force_rebond"]'), "did you mean 'peak_force_rebound'"),
        (('["9 MPa", "11 MPa"]', '["-1 MPa", "11 MPa"]'), "must be positive"),
        (('["9 MPa", "11 MPa"]', '["9 kg", "11 MPa"]'), "not in units of Pa"),
        (('kind = "sine"', 'kind = "ride"'), "unknown experiment kind 'ride'"),
        (('unit = "bmr"', 'unit = "nowhere.toml"'), "neither a built-in unit"),
    ],
)
def test_bad_sweep_files_are_one_line_errors_before_any_work(tmp_path, change, says):
    path = sweep_file(tmp_path, GOOD.replace(*change))
    out = tmp_path / "out"
    r = run_cli(path, "--output", out)
    assert r.returncode == 2, r.stderr
    assert says in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()  # nothing written


def test_an_unreachable_scheduler_is_a_one_line_error(tmp_path):
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    r = run_cli(sweep_file(tmp_path, GOOD), "--output", tmp_path / "out", "--scheduler", f"tcp://127.0.0.1:{port}")
    assert r.returncode == 2, r.stderr
    assert f"scheduler 'tcp://127.0.0.1:{port}': cannot connect" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out" / "results").exists()
