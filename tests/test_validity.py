"""Validity where the user looks: the result, a ValidityWarning, a stderr line, --strict."""

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

import hydrogas as hg
from hydrogas import gas_spring

INVALID = hg.Sine(5.0, "47.7 mm")  # the case: p1 falls below zero absolute


def run(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True)


def test_an_invalid_run_says_when_what_and_how_much(bmr):
    with pytest.warns(hg.ValidityWarning) as caught:
        res = hg.simulate(bmr, INVALID, cycles=2, points_per_cycle=90)
    assert not res.valid and len(caught) == 1
    bad = res.invalid
    # A second computation: the first sample at or below zero comes no earlier than the core's instant.
    first = res.time[np.argmax(res.p1 <= 0)]
    assert bad["quantity"] == "p1" and bad["value"] <= 0 and 0 < bad["time"] <= first
    reason = res.invalid_reason
    assert "p1" in reason and "rebound-chamber pressure" in reason and f"t = {hg.human(bad['time'], 's')}" in reason
    assert reason in str(caught[0].message) and "5 Hz / 47.7 mm" in str(caught[0].message)
    assert issubclass(hg.ValidityWarning, UserWarning)


def test_a_valid_run_warns_nothing_and_the_warning_is_filterable(bmr):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = hg.simulate(bmr, hg.Sine(2.0, 0.025), cycles=2, points_per_cycle=90)
    assert res.valid and res.invalid_reason is None
    with warnings.catch_warnings():
        warnings.simplefilter("error", hg.ValidityWarning)
        with pytest.raises(hg.ValidityWarning):
            hg.simulate(bmr, INVALID, cycles=1, points_per_cycle=40)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("ignore", hg.ValidityWarning)
        hg.simulate(bmr, INVALID, cycles=1, points_per_cycle=40)
    assert not caught


def test_a_batch_and_a_plan_give_one_warning_naming_the_invalid_points(bmr):
    sines = [hg.Sine(1.0, 0.01), hg.Sine(5.0, 0.05), hg.Sine(4.0, 0.05)]
    with pytest.warns(hg.ValidityWarning) as caught:
        results = hg.simulate_batch(bmr, sines, cycles=2, points_per_cycle=60)
    assert [r.valid for r in results] == [True, False, False]
    assert len(caught) == 1
    text = str(caught[0].message)
    assert f"{sum(not r.valid for r in results)} of {len(results)} runs" in text and "5 Hz / 50 mm" in text and "4 Hz / 50 mm" in text and "1 Hz / 10 mm" not in text
    with pytest.warns(hg.ValidityWarning) as caught:
        plan = hg.run_test_plan(bmr, hg.TestPlan([1, 5], [0.01, 0.05], cycles=2, points_per_cycle=60))
    assert len(caught) == 1
    bad = plan.summary[~plan.summary["valid"]]
    assert len(bad) == 1 and f"{len(bad)} of {len(plan.summary)} points of the test plan" in str(caught[0].message) and "5 Hz / 50 mm" in str(caught[0].message)
    assert not plan.valid and "5 Hz / 50 mm" in plan.invalid_reason


def test_the_helper_takes_a_result_a_reason_or_nothing():
    with pytest.warns(hg.ValidityWarning, match="fit: outside the model's validity: p1 fell"):
        assert hg.warn_if_invalid("p1 fell", "fit")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not hg.warn_if_invalid(None, "fit")


def test_the_real_gas_spring_warns_when_its_gas_leaves_the_table(bmr):
    # Adiabatic expansion from 205 K: the gas cools below the table's 200 K within the stroke.
    with pytest.warns(hg.ValidityWarning, match="gas temperature reached"):
        loop = gas_spring.gas_loop(bmr, 1.0, "50 mm", math.inf, gamma=None, temperature="205 K", cycles=1, points_per_cycle=40)
    assert not loop["valid"] and loop["temperature"].min() < 200
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert gas_spring.gas_loop(bmr, 1.0, "25 mm", "1 s", gamma=None, cycles=1, points_per_cycle=40)["valid"]


def test_the_command_line_names_time_and_quantity_and_strict_exits_4(tmp_path):
    out = tmp_path / "run.csv"
    args = ["simulate", "--frequency", "5", "--amplitude", "47.7mm", "--cycles", "2", "--points-per-cycle", "60", "--output", str(out)]
    r = run(*args)
    assert r.returncode == 0 and out.exists()
    line = next(l for l in r.stderr.splitlines() if "ValidityWarning" in l or "validity" in l)
    assert line.startswith("hydrogas: warning:") and "t = " in line and "p1" in line
    assert "OUTSIDE THE MODEL'S VALIDITY" in r.stdout
    r = run(*args, "--strict")
    assert r.returncode == 4 and "--strict" in r.stderr
    r = run("simulate", "--frequency", "2", "--amplitude", "25mm", "--cycles", "2", "--points-per-cycle", "60", "--output", str(out), "--strict")
    assert r.returncode == 0 and "warning" not in r.stderr
    r = run("test-plan", "--frequencies", "1,5", "--amplitudes", "10,50mm", "--cycles", "2", "--output", str(tmp_path / "plan"), "--strict")
    assert r.returncode == 4 and "1 of 4 points of the test plan outside the model's validity: 5 Hz / 50 mm: the rebound-chamber pressure" in r.stderr


def test_every_place_quotes_the_same_first_instant_and_minimum(bmr, tmp_path):
    """The result, its warning, the plan's summary and report, and the command line's
    stderr and notes give one sentence: when p1 first fell below zero, and its minimum
    with when, the minimum checked against the full record's own samples."""
    sine = hg.Sine(3.0, 0.05)
    with pytest.warns(hg.ValidityWarning) as caught:
        full = hg.simulate(bmr, sine, cycles=3, points_per_cycle=240)
    i = int(np.argmin(full.p1))
    bad = full.invalid
    assert (bad["lowest"], bad["lowest_time"]) == (full.p1[i], full.time[i])
    assert bad["lowest"] < bad["value"] <= 0 < bad["time"] < bad["lowest_time"]
    sentence = full.invalid_reason
    assert sentence == (f"the rebound-chamber pressure p1 fell below zero absolute at t = {hg.human(bad['time'], 's')} "
                        f"(minimum {hg.human(full.p1[i] / 1e6, 'MPa', 3)} at t = {hg.human(full.time[i], 's')}): real oil cavitates there")
    assert sentence in str(caught[0].message)
    # A plan keeps the last cycle only; its row quotes the whole run's minimum all the same.
    with pytest.warns(hg.ValidityWarning) as caught:
        plan = hg.run_test_plan(bmr, hg.TestPlan([3], [0.05], cycles=3, points_per_cycle=240))
    row = plan.summary.iloc[0]
    assert row["invalid_reason"] == sentence and row["min_p1"] == full.p1.min() and sentence in str(caught[0].message)
    assert plan.results[0].p1.min() >= full.p1.min()
    from hydrogas.report import validity_notes

    assert validity_notes(plan) == [f"3 Hz / 50 mm: {sentence}"]
    # The command line (its own sampling): the stderr warning, the printed note, summary.csv and the report agree.
    import html
    import pandas as pd

    r = run("test-plan", "--frequencies", "3", "--amplitudes", "50mm", "--cycles", "2", "--output", str(tmp_path / "plan"))
    assert r.returncode == 0, r.stderr
    written = pd.read_csv(tmp_path / "plan" / "summary.csv", comment="#").iloc[0]["invalid_reason"]
    assert written.startswith("the rebound-chamber pressure p1 fell below zero absolute at t = ") and "(minimum -" in written
    assert f"3 Hz / 50 mm: {written}" in r.stderr and f"3 Hz / 50 mm: {written}" in r.stdout
    assert html.escape(written) in (tmp_path / "plan" / "report.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("command", [["simulate"], ["test-plan"], ["demo"], ["gas-spring"], ["fv"]])
def test_every_simulating_command_takes_strict_and_the_solver_options(command):
    r = run(*command, "--help")
    assert r.returncode == 0
    for option in ("--strict", "--rtol", "--atol", "--method", "--step-budget"):
        assert option in r.stdout, (command, option)


@pytest.mark.parametrize("command", [["compare"], ["fit"]])
def test_compare_and_fit_take_the_solver_options(command):
    r = run(*command, "--help")
    for option in ("--rtol", "--atol", "--method", "--step-budget"):
        assert option in r.stdout, (command, option)
