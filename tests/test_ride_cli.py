"""``hydrogas ride`` and ``hydrogas ride-limit`` end to end, and their bad inputs."""

import subprocess
import sys

import pandas as pd
import pytest


def run(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True)


def test_ride_writes_series_summary_figures_and_report(tmp_path):
    out = tmp_path / "out"
    r = run("ride", "--vehicle", "bmr-pitch", "--road", "bump:60mm:1m:2m", "--speed", "15km/h", "--distance", "20m",
            "--compare", "--output", str(out))
    assert r.returncode == 0, r.stderr
    names = {p.name for p in out.iterdir()}
    for stem in ("seat_acceleration", "histograms", "unit_loops", "fig1_wheel_force"):
        assert {f"{stem}.png", f"{stem}.svg"} <= names
    assert {"series.parquet", "series_torsion_bar.parquet", "summary.csv", "report.html"} <= names
    summary = pd.read_csv(out / "summary.csv", comment="#")
    assert list(summary["suspension"]) == ["unit", "torsion-bar"]
    series = pd.read_parquet(out / "series.parquet")
    assert {"time", "seat_acc", "hull_pitch", "wheel_travel_5", "unit_force_0", "tyre_force_3"} <= set(series.columns)
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 4 and "src=\"http" not in html
    assert "a_w seat" in html and "seat:" in r.stdout and "wrote" in r.stdout


def test_ride_limit_writes_the_table_and_the_limit_speeds(tmp_path):
    out = tmp_path / "limit"
    r = run("ride-limit", "--vehicle", "bmr-quarter", "--classes", "D,F", "--speeds", "10..40km/h", "--points", "3",
            "--distance", "150m", "--output", str(out))
    assert r.returncode == 0, r.stderr
    table = pd.read_csv(out / "ride_limit.csv", comment="#")
    assert len(table) == 6 and set(table["road_class"]) == {"D", "F"}
    assert list(table["speed"][:3] * 3.6) == pytest.approx([10, 25, 40])
    limits = pd.read_csv(out / "limit_speeds.csv", comment="#")
    assert list(limits["road_class"]) == ["D", "F"]
    # Rougher roads absorb more at the same speed.
    d, f = (table[table["road_class"] == c]["absorbed_power"].to_numpy() for c in "DF")
    assert (f > d).all()
    assert (out / "ride_limit.png").exists() and (out / "report.html").exists()
    assert "class D" in r.stdout


@pytest.mark.parametrize("args,words", [
    (("--road", "iso8608:K"), "road class 'K': unknown"),
    (("--road", "iso8608:D", "--speed=-5km/h"), "speed: must be positive"),
    (("--road", "iso8608:D", "--distance=-1km"), "distance: must be positive"),
    (("--road", "iso8608:D", "--set", "station[2].position=9 m"), "station[2].position: 9 m behind the front is outside the hull"),
    (("--road", "iso8608:D", "--set", "station_defaults.arm.unit_arm_point=0.8 m"), "cannot reach the arm"),
    (("--road", "iso8608:D", "--set", "station[1].unit=nowhere.toml"), "neither a built-in unit"),
    (("--road", "iso8608:D", "--set", "hull.mass=5 t"), "cannot carry its static load"),
    (("--road", "sine:2cm"), "expected sine:AMPLITUDE:WAVELENGTH"),
])
def test_bad_inputs_are_one_line_before_any_work(tmp_path, args, words):
    out = tmp_path / "never"
    full = ["ride", "--vehicle", "bmr-pitch", "--speed", "30km/h", "--distance", "1km", "--output", str(out)]
    for a in args:  # later options win
        full.append(a)
    r = run(*full)
    assert r.returncode == 2, (r.stdout, r.stderr)
    line = r.stderr.strip()
    assert "\n" not in line and words in line, line
    assert not out.exists()


def test_a_bad_key_names_its_file_and_line(tmp_path):
    bad = tmp_path / "v.toml"
    bad.write_text('name = "v"\n[hull]\nmass = "5 t"\n[[station]]\nunit = "bmr"\nwheel_mass = "200 kg"\ntyre_stifness = "1 MN/m"\n')
    r = run("ride", "--vehicle", str(bad), "--road", "iso8608:D", "--speed", "30km/h", "--distance", "1km",
            "--output", str(tmp_path / "o"))
    assert r.returncode == 2
    assert f"{bad}:7:" in r.stderr and "did you mean 'tyre_stiffness'?" in r.stderr
    assert not (tmp_path / "o").exists()


def test_ride_limit_bad_class_before_any_work(tmp_path):
    r = run("ride-limit", "--classes", "C,X", "--output", str(tmp_path / "o"))
    assert r.returncode == 2 and "road class 'X': unknown" in r.stderr
    assert not (tmp_path / "o").exists()


def test_a_ride_whose_chamber_drains_stops_there_with_one_reason(tmp_path):
    # The paper model keeps no oil mass: on this resonant sine bmr-quarter's compression chamber
    # drains at about 47 s (docs/vehicle.md section 8.2); the ride stops there, exit 3, one line.
    out = tmp_path / "out"
    r = run("ride", "--vehicle", "bmr-quarter", "--road", "sine:50mm:2m", "--speed", "30km/h", "--distance", "400m",
            "--output", str(out))
    assert r.returncode == 3, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if "warning" not in ln]
    assert len(lines) == 1 and "station 0: the compression chamber volume went to zero" in lines[0], r.stderr
    assert "solver stopped at t = 47.1" in lines[0], lines[0]
    assert not out.exists()


def test_ride_limit_marks_a_drained_chamber_as_a_failed_point_with_its_reason_and_time(tmp_path):
    out = tmp_path / "limit"
    r = run("ride-limit", "--vehicle", "bmr-pitch", "--classes", "F", "--speeds", "20..25km/h", "--points", "2",
            "--distance", "1km", "--output", str(out))
    assert r.returncode == 0, r.stderr
    table = pd.read_csv(out / "ride_limit.csv", comment="#")
    assert len(table) == 2 and not table["valid"].any() and table["absorbed_power"].isna().all()
    for reason in table["invalid_reason"]:
        assert "solver stopped at t = " in reason and "compression chamber volume went to zero" in reason, reason
        assert "state [" not in reason and len(reason) < 200, reason  # one sentence, not the state's tens of values


def test_a_speed_range_takes_its_unit_at_either_end_or_both():
    from hydrogas.cli.ride import parse_speeds
    from hydrogas.errors import HydrogasError
    from hydrogas.ride.run import speed_si

    mph = 1609.344 / 3600
    for text in ("10..20mph", "10mph..20mph", "10 mph .. 20", "1e1..2e1 mph"):
        assert [speed_si(v) for v in parse_speeds(text, 3)] == pytest.approx([10 * mph, 15 * mph, 20 * mph]), text
    assert [speed_si(v) for v in parse_speeds("5..60km/h", 12)] == pytest.approx([v / 3.6 for v in range(5, 65, 5)])
    with pytest.raises(HydrogasError, match="the range's ends in two units"):
        parse_speeds("10mph..20km/h")
