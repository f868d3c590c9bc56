"""Parameter files a designer can write: diameters, inheritance, gauge pressures, every key shown."""

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

import hydrogas as hg

README = Path(__file__).parent.parent / "README.md"


def run(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True)


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_diameters_stand_for_areas(tmp_path, bmr):
    path = write(tmp_path, "bore.toml", 'base = "bmr"\n[piston]\nbore = "99 mm"\nrod_diameter = "80 mm"\n[orifice]\ndiameter = "5.5 mm"\n')
    unit = hg.load_unit(path)
    assert unit["piston.area"] == pytest.approx(math.pi * 0.099**2 / 4, rel=1e-15)
    assert unit["piston.rod_area"] == pytest.approx(math.pi * 0.08**2 / 4, rel=1e-15)
    assert unit["orifice.area"] == pytest.approx(math.pi * 0.0055**2 / 4, rel=1e-15)
    assert unit["gas.pressure"] == bmr["gas.pressure"]
    assert hg.load_unit("bmr", {"floating_piston.diameter": "64 mm"})["floating_piston.area"] == pytest.approx(math.pi * 0.064**2 / 4)


def test_an_area_and_its_diameter_together_name_the_conflict(tmp_path):
    path = write(tmp_path, "both.toml", 'base = "bmr"\n[piston]\narea = "0.0077 m^2"\nbore = "99 mm"\n')
    with pytest.raises(hg.ParameterError) as err:
        hg.load_unit(path)
    text = str(err.value)
    assert f"{path}:4" in text and "'piston.area' or 'piston.bore', not both" in text and f"{path}:3" in text
    r = run("simulate", "--unit", str(path), "--frequency", "1", "--amplitude", "1mm", "--output", str(tmp_path / "a.csv"))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "not both" in r.stderr
    with pytest.raises(hg.ParameterError, match="diameter must be positive"):
        hg.load_unit("bmr", {"piston.bore": "-1 mm"})


def test_a_file_states_only_what_differs_from_its_base(tmp_path, bmr):
    path = write(tmp_path, "mine.toml", 'base = "bmr"\nname = "mine"\n[gas]\npressure = "12 MPa"\n')
    unit = hg.load_unit(path)
    assert unit.name == "mine" and unit.model == "paper" and unit["gas.pressure"] == 12e6
    assert {k: v for k, v in unit.values.items() if k != "gas.pressure"} == {k: v for k, v in bmr.values.items() if k != "gas.pressure"}
    # A chain through a relative path: the second file's base is the first, beside it.
    sub = tmp_path / "variants"
    sub.mkdir()
    child = write(sub, "child.toml", 'base = "../mine.toml"\n[piston]\nbore = "100 mm"\n')
    grandchild = hg.load_unit(child)
    assert grandchild["gas.pressure"] == 12e6 and grandchild["piston.area"] == pytest.approx(math.pi * 0.01 / 4)
    # The same run, from the file and from the built-in with the override.
    a = hg.simulate(unit, hg.Sine(2.0, 0.025), cycles=1, points_per_cycle=40)
    b = hg.simulate(hg.load_unit("bmr", {"gas.pressure": "12 MPa"}), hg.Sine(2.0, 0.025), cycles=1, points_per_cycle=40)
    assert (a.force == b.force).all()


def test_a_base_that_is_missing_or_circular_is_named(tmp_path):
    write(tmp_path, "a.toml", 'base = "b.toml"\n')
    write(tmp_path, "b.toml", 'base = "a.toml"\n')
    with pytest.raises(hg.ParameterError, match="'base' goes round in a circle"):
        hg.load_unit(tmp_path / "a.toml")
    path = write(tmp_path, "c.toml", 'base = "nowhere.toml"\n')
    with pytest.raises(hg.ParameterError, match=rf"{re.escape(str(path))}:1: base 'nowhere.toml': neither a built-in unit"):
        hg.load_unit(path)


def test_the_readme_extended_fragment_works_on_its_own(tmp_path):
    text = README.read_text()
    block = next(b for b in re.findall(r"```toml\n(.*?)```", text, re.S) if 'model = "extended"' in b)
    unit = hg.load_unit(write(tmp_path, "fragment.toml", block))
    assert unit.model == "extended" and unit["oil.air_fraction"] == 0.005
    assert unit["valve.rebound_blowoff.cracking_pressure"] == 3e6
    res = hg.simulate(unit, hg.Sine(2.0, 0.025), cycles=1, points_per_cycle=40)
    assert res.valid


def test_gauge_pressures_are_taken_against_the_stated_atmosphere(tmp_path, bmr):
    assert hg.load_unit("bmr", {"gas.pressure": "100 barg"})["gas.pressure"] == pytest.approx(100e5 + 101325)
    assert hg.load_unit("bmr", {"gas.pressure": "10 MPa gauge"})["gas.pressure"] == pytest.approx(10e6 + 101325)
    path = write(tmp_path, "gauge.toml", 'base = "bmr"\nmodel = "extended"\n[oil]\natmospheric_pressure = "90 kPa"\n'
                                         '[gas]\npressure = "9.91 MPa (gauge)"\n')
    unit = hg.load_unit(path)
    assert unit["gas.pressure"] == pytest.approx(9.91e6 + 90e3)
    # The same unit as the absolute pressure gives the same run.
    same = hg.load_unit(path, {"gas.pressure": "10 MPa"})
    a, b = (hg.simulate(u, hg.Sine(1.0, 0.01), cycles=1, points_per_cycle=40) for u in (unit, same))
    assert abs(a.force - b.force).max() < 1e-6 * abs(a.force).max()
    with pytest.raises(hg.ParameterError, match="only where an absolute pressure is meant"):
        hg.load_unit("bmr-extended", {"valve.v.direction": "rebound", "valve.v.area": "1 mm^2",
                                       "valve.v.full_open_pressure": "40 barg"})
    r = run("simulate", "--set", "gas.pressure=100 barg", "--frequency", "1", "--amplitude", "0", "--cycles", "1",
            "--points-per-cycle", "10", "--output", str(tmp_path / "g.csv"))
    assert r.returncode == 0, r.stderr


def test_params_show_lists_every_key_the_model_takes():
    r = run("params", "show", "bmr-extended")
    assert r.returncode == 0, r.stderr
    for key in ("end_stop.stiffness", "oil.air_fraction", "gas.temperature", "gas.time_constant", "gas.heat_capacity_ratio",
                "gas.model", "valve.NAME.direction", "valve.NAME.area", "valve.NAME.cracking_pressure", "piston.bore",
                "orifice.diameter", "piston.rod_diameter"):
        assert key in r.stdout, key
    line = next(l for l in r.stdout.splitlines() if "piston.bore" in l)
    assert f"{math.sqrt(4 * 0.007697 / math.pi):.6g}" in line


def test_orifice_count_is_one_meaning_in_both_models():
    # The case, 2 Hz / 25 mm: two orifices of the same area quarter the damping in
    # both models alike; two of half the area leave it as it was.
    def damping(model, **kw):
        unit = hg.load_unit("bmr", {"model": model, **kw})
        return hg.simulate(unit, hg.Sine(2.0, 0.025), cycles=3, points_per_cycle=200).last_cycle().peaks()["peak_damping_force_rebound"]

    for model in ("paper", "extended"):
        one = damping(model)
        assert damping(model, **{"orifice.count": 2}) / one == pytest.approx(0.25, abs=0.03)
        assert damping(model, **{"orifice.count": 2, "orifice.area": "1.187915e-5 m^2"}) == pytest.approx(one, rel=1e-3)


def test_the_readme_parameter_file_example_loads(tmp_path):
    block = next(b for b in re.findall(r"```toml\n(.*?)```", README.read_text(), re.S) if 'bore = "100 mm"' in b)
    unit = hg.load_unit(write(tmp_path, "example.toml", block))
    assert unit["gas.pressure"] == pytest.approx(119e5 + 101325) and unit["piston.area"] == pytest.approx(math.pi * 0.01 / 4)
