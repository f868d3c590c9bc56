"""The paper's test plan on the BMR unit: trends, validity, and the command's input checks."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import hydrogas as hg

# docs/physics.md section 6: the six points of the 25 where the rebound chamber falls below zero absolute.
PAPER_INVALID = {(3.0, 0.05), (4.0, 0.04), (4.0, 0.05), (5.0, 0.03), (5.0, 0.04), (5.0, 0.05)}


@pytest.fixture(scope="module")
def plan(bmr):
    return hg.run_test_plan(bmr, hg.TestPlan())


def test_the_plan_has_every_point_and_its_columns(plan):
    s = plan.summary
    assert len(s) == 25 and len(plan.results) == 25
    assert set(zip(s["frequency"], s["amplitude"])) == {(f, a) for f in (1.0, 2.0, 3.0, 4.0, 5.0) for a in (0.01, 0.02, 0.03, 0.04, 0.05)}
    for col in ["peak_velocity_rebound", "peak_damping_force_compression", "energy_per_cycle", "equivalent_damping", "dynamic_stiffness", "valid"]:
        assert col in s
    cycles = plan.cycles()
    assert len(cycles) == 25 * 721
    assert list(cycles.columns[:3]) == ["point", "frequency", "amplitude"]
    assert tuple(cycles.columns[3:]) == hg.COLUMNS


def test_invalid_points_are_the_ones_model_md_lists_with_their_time_and_quantity(plan):
    s = plan.summary
    flagged = {(r.frequency, r.amplitude) for r in s.itertuples() if not r.valid}
    assert flagged == PAPER_INVALID
    bad = s[~s["valid"]]
    assert (bad["invalid_quantity"] == "p1").all()
    assert (bad["invalid_time"] > 0).all() and (bad["invalid_time"] < 1.0).all()
    assert (bad["min_p1"] < 0).all()
    assert s[s["valid"]]["invalid_time"].isna().all()
    assert (s[s["valid"]][["min_p1", "min_p2"]] > 0).all().all()


def test_peak_damping_rises_with_frequency_and_with_amplitude_over_valid_points(plan):
    s = plan.summary[plan.summary["valid"]]
    for key, sign in [("peak_damping_force_rebound", 1), ("peak_damping_force_compression", -1)]:
        for a, rows in s.groupby("amplitude"):
            values = sign * rows.sort_values("frequency")[key].to_numpy()
            assert (np.diff(values) > 0).all(), (key, a, values)
        for f, rows in s.groupby("frequency"):
            values = sign * rows.sort_values("amplitude")[key].to_numpy()
            assert (np.diff(values) > 0).all(), (key, f, values)


def test_the_gas_spring_is_progressive_and_stores_more_than_a_linear_spring(plan):
    from hydrogas.testplan import linear_spring

    curve = plan.static
    order = np.argsort(-curve.displacement)  # compression rising
    stiffness = curve.stiffness[order]
    assert (np.diff(stiffness) > 0).all()
    lin_force, lin_energy = linear_spring(curve)
    i = int(np.argmin(curve.displacement))  # 50 mm compression
    assert curve.displacement[i] == pytest.approx(-0.05)
    assert curve.energy[i] > lin_energy[i] > 0
    # The linear spring shares the load and the rate at mid-stroke.
    mid = int(np.argmin(np.abs(curve.displacement)))
    assert lin_force[mid] == pytest.approx(curve.force[mid])


def test_a_plan_from_roads_maps_speed_over_wavelength_to_frequency(bmr):
    plan = hg.TestPlan.from_roads(["18 km/h", "36 km/h"], ["2 m", "4 m"], amplitudes=["20 mm"], cycles=2)
    assert sorted(plan.frequencies) == pytest.approx([1.25, 2.5, 2.5, 5.0])
    result = hg.run_test_plan(bmr, plan)
    s = result.summary
    assert np.allclose(s["frequency"], s["speed"] / s["wavelength"])


def run(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", "test-plan", *args], capture_output=True, text=True)


@pytest.mark.parametrize(
    "args, says",
    [
        (["--frequencies", ""], "empty"),
        (["--frequencies", "1,,2"], "empty item"),
        (["--frequencies=-1,2"], "frequencies: must be positive"),
        (["--frequencies", "0,2"], "frequencies: must be positive"),
        (["--amplitudes", "10,300mm"], "would empty the gas volume"),
        (["--amplitudes", "10,20kg"], "not in units of m"),
        (["--speeds", "5,10km/h"], "go together"),
        (["--cycles", "0"], "cycles"),
    ],
)
def test_bad_arguments_get_one_line_before_any_work(tmp_path, args, says):
    out = tmp_path / "plan"
    r = run(*args, "--output", str(out))
    assert r.returncode == 2, r.stderr
    assert says in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not any(out.iterdir()) if out.exists() else True


def test_an_unwritable_output_folder_is_refused(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = run("--output", str(blocker / "inside"))
    assert r.returncode == 2 and "output" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_the_command_writes_its_files_and_names_the_invalid_points(tmp_path):
    out = tmp_path / "plan"
    r = run("--frequencies", "2,5", "--amplitudes", "20,50mm", "--cycles", "3", "--output", str(out))
    assert r.returncode == 0, r.stderr
    names = {p.name for p in out.iterdir()}
    assert {"summary.csv", "cycles.csv", "report.html"} <= names
    for stem in ["loops", "damping_2hz", "damping_5hz", "peak_damping", "characteristic", "static"]:
        assert {f"{stem}.png", f"{stem}.svg"} <= names, stem
    s = pd.read_csv(out / "summary.csv", comment="#")
    assert len(s) == 4 and s["valid"].sum() == 3
    assert "1 of 4 points are outside the model's validity" in r.stdout
    assert "5 Hz / 50 mm" in r.stdout


def test_a_point_whose_solve_fails_is_a_row_marked_invalid_and_the_rest_complete(tmp_path):
    # 5 Hz at 97 % of the extension stroke empties the compression chamber (the
    # solver stops); the other points run as they would alone.
    import warnings

    from hydrogas.report import validity_notes, write_test_plan

    unit = hg.load_unit("bmr")
    a = 0.97 * unit.stroke()[1]
    plan = hg.TestPlan(frequencies=[1, 5], amplitudes=[0.01, a], cycles=2, points_per_cycle=50)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hg.ValidityWarning)
        result = hg.run_test_plan(unit, plan)
    s = result.summary
    assert len(s) == 4 and [r is None for r in result.results] == [False, False, False, True]
    failed = s[s["invalid_quantity"] == "solver"]
    assert list(zip(failed["frequency"], failed["amplitude"])) == [(5.0, a)]
    assert "the compression chamber volume went to zero" in failed["invalid_reason"].iloc[0]
    single = hg.simulate(unit, hg.Sine(5, 0.01), cycles=2, points_per_cycle=50).last_cycle().peaks()
    assert s.iloc[2]["peak_force_rebound"] == single["peak_force_rebound"]  # as the point alone gives it
    assert any("the solve failed" in n for n in validity_notes(result))
    written = write_test_plan(result, tmp_path / "out")
    text = (tmp_path / "out" / "summary.csv").read_text()
    body = "\n".join(line for line in text.splitlines() if not line.startswith("#"))
    assert body.count("the solve failed") == 1  # the row; the '#' header's invalid_reason names it too
    assert hg.load_table(tmp_path / "out" / "summary.csv").attrs["invalid_reason"].count("the solve failed") == 1
    assert all(p.exists() for p in written)
    assert len(result.cycles()["point"].unique()) == 3
