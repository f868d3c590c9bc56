"""Solver settings: refused where meaningless, atol following rtol, stated in the outputs, the step budget foreseen."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

import hydrogas as hg
from hydrogas.simulation import check_step_budget


def run(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True)


def test_loose_tolerances_are_refused_or_warned():
    with pytest.raises(hg.ParameterError, match="rtol: 0.5 is looser than 0.01"):
        hg.SolverSettings(rtol=0.5)
    with pytest.raises(hg.ParameterError, match="atol"):
        hg.SolverSettings(atol=0.02)
    with pytest.raises(hg.ParameterError, match="tighter than double precision"):
        hg.SolverSettings(rtol=1e-20)
    with pytest.warns(hg.AccuracyWarning, match="rtol 0.005"):
        hg.SolverSettings(rtol=5e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hg.SolverSettings(rtol=1e-3)


def test_atol_follows_rtol_unless_given():
    assert hg.SolverSettings().atol == pytest.approx(1e-7)
    assert hg.SolverSettings(rtol=1e-9).atol == pytest.approx(1e-11)
    assert hg.SolverSettings(rtol=1e-9, atol=1e-6).atol == 1e-6


def test_a_tighter_rtol_really_tightens_the_run(bmr):
    sine = hg.Sine(2.0, 0.025)
    runs = {rtol: hg.simulate(bmr, sine, cycles=2, points_per_cycle=60, rtol=rtol) for rtol in (1e-6, 1e-8, 1e-10, 1e-12)}
    steps = {k: r.stats["accepted_steps"] for k, r in runs.items()}
    assert steps[1e-6] < steps[1e-8] < steps[1e-10] < steps[1e-12]
    assert steps[1e-12] > 3 * steps[1e-10]  # with atol fixed at 1e-7 they took nearly the same steps
    ref = runs[1e-12].force
    errors = {k: np.max(np.abs(runs[k].force - ref)) for k in (1e-6, 1e-8, 1e-10)}
    assert errors[1e-10] < errors[1e-8] / 10 < errors[1e-6] / 100, errors


def test_the_result_and_the_summary_state_the_settings(bmr, tmp_path):
    settings = hg.SolverSettings(rtol=1e-7, method="rodas4")
    res = hg.simulate(bmr, hg.Sine(1.0, 0.01), cycles=1, points_per_cycle=40, solver=settings)
    assert res.solver == settings and res.solver.atol == pytest.approx(1e-9)
    r = run("simulate", "--frequency", "1", "--amplitude", "10mm", "--cycles", "1", "--rtol", "1e-8",
            "--output", str(tmp_path / "a.csv"))
    assert r.returncode == 0, r.stderr
    assert "solver rodas4p, rtol 1e-08, atol 1e-10, step budget 2000000" in r.stdout


def test_the_step_budget_is_foreseen_before_the_work(bmr):
    sine = hg.Sine(2.0, 0.025)
    settings = hg.SolverSettings(rtol=1e-8)
    estimate = hg.estimate_steps(bmr, sine, 4, settings)
    actual = hg.simulate(bmr, sine, cycles=4, points_per_cycle=60, solver=settings).stats
    taken = actual["accepted_steps"] + actual["rejected_steps"]
    assert abs(estimate / taken - 1) < 0.1, (estimate, taken)
    assert hg.estimate_steps(bmr, sine, 4, settings, probe=False) >= estimate  # the quick guess errs high
    with pytest.raises(hg.ParameterError, match=r"needs about \d+ steps .*--step-budget \d+"):
        check_step_budget(bmr, sine, 4, hg.SolverSettings(rtol=1e-8, step_budget=taken // 2))
    with pytest.raises(hg.ParameterError, match="step_budget"):
        hg.simulate(bmr, sine, cycles=4, solver=hg.SolverSettings(rtol=1e-8, step_budget=taken // 2))
    check_step_budget(bmr, sine, 4, hg.SolverSettings(rtol=1e-8, step_budget=2 * estimate))


@pytest.mark.parametrize(
    "args, says",
    [
        (["simulate", "--frequency", "2", "--amplitude", "25mm", "--rtol", "0.5"], "rtol: 0.5 is looser than 0.01"),
        (["simulate", "--frequency", "2", "--amplitude", "25mm", "--atol", "0.5"], "atol: 0.5 is looser than 0.01"),
        (["simulate", "--frequency", "2", "--amplitude", "25mm", "--step-budget", "300"], "--step-budget"),
        (["test-plan", "--rtol", "0.5"], "rtol: 0.5"),
        (["demo", "--method", "radau"], "unknown integrator 'radau'"),
        (["gas-spring", "--rtol", "0.5"], "rtol: 0.5"),
        (["fv", "--rtol", "0.5"], "rtol: 0.5"),
    ],
)
def test_bad_solver_settings_are_one_line_errors_before_any_work(tmp_path, args, says):
    target = tmp_path / ("out.csv" if args[0] == "simulate" else "out")
    r = run(*args, "--output", str(target))
    assert r.returncode == 2, r.stderr
    assert says in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not target.exists()


def test_a_loose_tolerance_warns_on_stderr(tmp_path):
    r = run("simulate", "--frequency", "2", "--amplitude", "25mm", "--cycles", "1", "--rtol", "5e-3", "--output", str(tmp_path / "a.csv"))
    assert r.returncode == 0
    assert "hydrogas: warning: rtol 0.005" in r.stderr and "atol 5e-05" in r.stdout
