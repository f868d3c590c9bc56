"""Vehicle files: the built-in vehicles' numbers, the arm's geometry, the error rules."""

import math

import pytest

import hydrogas as hg
from hydrogas.errors import ParameterError
from hydrogas.ride.vehicle import TrailingArm, load_vehicle

GOOD = """\
name = "test-pair"
suspension = "unit"

[hull]
mass = "6 t"
pitch_inertia = "9000 kg*m^2"
length = "4 m"
cg = "2 m"
seat = "1 m"

[station_defaults]
unit = "bmr"
wheel_mass = "200 kg"
tyre_stiffness = "1 MN/m"
tyre_damping = "1 kN*s/m"

[[station]]
position = "1 m"

[[station]]
position = "3 m"
tyre_stiffness = "1.2 MN/m"
"""


def write(tmp_path, text, name="v.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_file_reads_into_the_interface_spec(tmp_path):
    v = load_vehicle(write(tmp_path, GOOD))
    s = v.spec
    assert s["name"] == "test-pair" and s["gravity"] == 9.81
    assert s["hull"] == {"mass": 6000.0, "pitch_inertia": 9000.0, "seat_x": 1.0}
    assert [st["x"] for st in s["stations"]] == [1.0, -1.0]
    assert [st["tyre_stiffness"] for st in s["stations"]] == [1e6, 1.2e6]
    assert s["stations"][0]["mounting"] == {"kind": "direct"}
    assert s["stations"][0]["suspension"]["kind"] == "unit"
    assert s["stations"][0]["suspension"]["values"]["gas.pressure"] == 1e7


def test_unit_overrides_and_model_per_station(tmp_path):
    text = GOOD.replace('position = "3 m"', 'position = "3 m"\nmodel = "extended"\nset = { "gas.pressure" = "12 MPa" }')
    v = load_vehicle(write(tmp_path, text))
    sus = v.spec["stations"][1]["suspension"]
    assert sus["model"] == "extended" and sus["values"]["gas.pressure"] == 12e6
    assert v.spec["stations"][0]["suspension"]["values"]["gas.pressure"] == 1e7


def test_a_unit_file_relative_to_the_vehicle_file(tmp_path):
    (tmp_path / "my.toml").write_text(hg.load_unit("bmr").with_overrides({"gas.pressure": "11 MPa"}).to_toml())
    v = load_vehicle(write(tmp_path, GOOD.replace('unit = "bmr"', 'unit = "my.toml"')))
    assert v.spec["stations"][0]["suspension"]["values"]["gas.pressure"] == 11e6


@pytest.mark.parametrize("change,line,words", [
    (('mass = "6 t"', 'mass = "-6 t"'), 5, "hull.mass: must be positive"),
    (('mass = "6 t"', 'mass = "6 m"'), 5, "not in units of kg"),
    (('position = "3 m"', 'position = "4.5 m"'), 21, "station[1].position: 4.5 m behind the front is outside the hull"),
    (('tyre_damping = "1 kN*s/m"', 'tyre_dampin = "1 kN*s/m"'), 15, "did you mean 'tyre_damping'?"),
    (('unit = "bmr"', 'unit = "missing.toml"'), 12, "neither a built-in unit"),
    (('suspension = "unit"', 'suspension = "torsion_bar"'), 2, "did you mean 'torsion-bar'?"),
    (('[hull]', '[hul]'), 4, "did you mean 'hull'?"),
    (('tyre_stiffness = "1.2 MN/m"', 'tyre_stiffness = "0 MN/m"'), 22, "station[1].tyre_stiffness: must be positive"),
])
def test_bad_values_name_file_line_and_key(tmp_path, change, line, words):
    p = write(tmp_path, GOOD.replace(*change))
    with pytest.raises(ParameterError) as e:
        load_vehicle(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}:{line}:"), msg
    assert words in msg
    assert "\n" not in msg


ARM = """
[station_defaults.arm]
length = "0.5 m"
angle = "20 deg"
unit_hull_point = ["-0.35 m", "0.35 m"]
unit_arm_point = "0.3 m"
"""


def test_an_arm_that_cannot_reach(tmp_path):
    text = GOOD.replace("[[station]]", ARM + "\n[[station]]", 1).replace('unit_arm_point = "0.3 m"', 'unit_arm_point = "0.7 m"')
    p = write(tmp_path, text)
    with pytest.raises(ParameterError) as e:
        load_vehicle(p)
    assert str(e.value).startswith(f"{p}:22:") and "cannot reach" in str(e.value)


def test_a_unit_through_the_pivot_cannot_work_the_arm(tmp_path):
    # The unit's line through the pivot: no lever, motion ratio zero.
    text = GOOD.replace("[[station]]", ARM + "\n[[station]]", 1).replace('["-0.35 m", "0.35 m"]', '["-0.6 m", "-0.218 m"]')
    with pytest.raises(ParameterError, match="cannot work the arm"):
        load_vehicle(write(tmp_path, text))


def test_overrides_by_path(tmp_path):
    v = load_vehicle(write(tmp_path, GOOD), overrides={"hull.mass": "7 t", "station[0].wheel_mass": "210 kg",
                                                      "station[*].tyre_damping": "2 kN*s/m"})
    assert v.spec["hull"]["mass"] == 7000.0
    assert [s["wheel_mass"] for s in v.spec["stations"]] == [210.0, 200.0]
    assert [s["tyre_damping"] for s in v.spec["stations"]] == [2000.0, 2000.0]
    with pytest.raises(ParameterError, match="has 2 stations"):
        load_vehicle(write(tmp_path, GOOD), overrides={"station[5].wheel_mass": "1 kg"})


def test_a_units_parameter_by_path_as_the_readme_and_sweeps_spell_it(tmp_path):
    # Past `set` the rest of the path is the unit's own dotted name, as in the file's set table.
    every = load_vehicle(write(tmp_path, GOOD), overrides={"station_defaults.set.gas.pressure": "12 MPa"})
    one = load_vehicle(write(tmp_path, GOOD), overrides={"station[1].set.gas.pressure": "12 MPa"})
    assert [s["suspension"]["values"]["gas.pressure"] for s in every.spec["stations"]] == [12e6, 12e6]
    assert [s["suspension"]["values"]["gas.pressure"] for s in one.spec["stations"]] == [1e7, 12e6]
    pitch = load_vehicle("bmr-pitch", overrides={"station[1].arm.length": "0.55 m"})  # a table's key as before
    assert [s["mounting"]["arm_length"] for s in pitch.spec["stations"][:3]] == [pytest.approx(x) for x in (0.5, 0.55, 0.5)]
    with pytest.raises(ParameterError, match="did you mean 'gas.pressure'"):
        load_vehicle(write(tmp_path, GOOD), overrides={"station[0].set.gas.presure": "12 MPa"})


def test_an_overriding_unit_file_is_found_from_the_working_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.toml").write_text('base = "bmr"\n[gas]\npressure = "12 MPa"\n')
    v = load_vehicle("bmr-quarter", overrides={"station[0].unit": "mine.toml"})  # not the built-in's folder
    assert v.spec["stations"][0]["suspension"]["values"]["gas.pressure"] == 12e6
    with pytest.raises(ParameterError, match="did you mean 'bmr'"):
        load_vehicle("bmr-quarter", overrides={"station[0].unit": "bmrr"})


def test_arm_motion_ratio_is_the_derivative_of_the_unit_length():
    arm = TrailingArm(0.5, math.radians(20), (-0.35, 0.35), 0.3)
    for w in (-0.12, -0.05, 0.0, 0.04, 0.1):
        h = 1e-6
        fd = (arm.unit_length(w + h) - arm.unit_length(w - h)) / (2 * h)
        assert float(arm.motion_ratio(w)) == pytest.approx(float(fd), rel=1e-7)
    assert float(arm.motion_ratio(0.0)) < 0  # bump shortens the unit


def test_bmr_pitch_puts_every_unit_at_mid_stroke_by_its_numbers():
    v = load_vehicle("bmr-pitch")
    unit = hg.load_unit("bmr")
    s = v.spec
    assert len(s["stations"]) == 6
    # The hull's weight over six stations, through the arm, is the unit's mid-stroke force.
    mr = float(v.motion_ratio(0, 0.0))
    assert mr == pytest.approx(-0.625812, abs=5e-7)  # the number the file's comment states
    per_station = -unit.static_force(0.0) * abs(mr) / s["gravity"]
    assert s["hull"]["mass"] == pytest.approx(6 * per_station, rel=1e-6)
    # The CG at the stations' centroid: every station the same share.
    assert sum(st["x"] for st in s["stations"]) == pytest.approx(0.0, abs=1e-12)
    assert all(st["mounting"]["kind"] == "trailing_arm" for st in s["stations"])


def test_bmr_quarter_carries_the_units_mid_stroke_force_directly():
    v = load_vehicle("bmr-quarter")
    unit = hg.load_unit("bmr")
    assert v.spec["hull"]["mass"] * v.spec["gravity"] == pytest.approx(-unit.static_force(0.0), rel=1e-6)
    assert v.spec["stations"][0]["mounting"] == {"kind": "direct"}
    assert v.spec["hull"]["pitch_inertia"] == 0.0


def test_every_number_of_the_built_in_files_is_marked_sourced_derived_or_assumed():
    from importlib import resources

    for name in hg.available_vehicles():
        text = (resources.files("hydrogas") / "data" / "vehicles" / f"{name}.toml").read_text()
        for number, line in enumerate(text.splitlines(), start=1):
            code = line.split("#", 1)[0]
            if "=" in code and any(ch.isdigit() for ch in code) and not code.strip().startswith(("name", "position")):
                assert any(tag in line for tag in ("[sourced]", "[derived]", "[assumed]")), f"{name}:{number}: {line}"


def test_an_invalid_ride_says_which_station_and_when_in_the_one_validity_wording():
    import re
    import warnings

    import numpy as np

    from hydrogas.ride.road import ISO8608

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hg.ValidityWarning)
        r = hg.ride("bmr-pitch", ISO8608("E", seed=0), "25 km/h", "100 m")
    assert not r.valid
    m = re.fullmatch(r"stations\[(\d)\]: the rebound-chamber pressure p1 fell below zero absolute at t = ([0-9.]+) s: "
                     r"real oil cavitates there", r.invalid_reason)
    assert m, r.invalid_reason
    k, when = int(m.group(1)), float(m.group(2))
    # The sampled series agrees: that station's p1 first goes below zero within a sample of the stated time.
    t, p1 = r.data["time"], r.data[f"p1_{k}"]
    first = t[np.argmax(p1 < 0)]
    assert (p1 < 0).any() and abs(first - when) <= 1.5 / r.sample_rate, (first, when)
    assert (p1[t < when - 1.5 / r.sample_rate] >= 0).all()
