"""The core against an independent SciPy implementation of docs/physics.md section 3."""

import numpy as np
import pytest

import hydrogas as hg
from reference.scipy_model import BMR, simulate_sine

# 1 Hz / 10 mm, 2 Hz / 25 mm and 5 Hz / 20 mm as the issue asks, plus the
# paper's characteristic point and a cavitating corner of its plan.
POINTS = [(1.0, 0.010), (2.0, 0.025), (5.0, 0.020), (2.0, 0.030), (3.0, 0.040), (5.0, 0.050)]


@pytest.fixture(scope="module")
def references():
    return {p: simulate_sine(BMR, *p, cycles=5, points_per_cycle=720, rtol=1e-10, method="LSODA") for p in POINTS}


@pytest.mark.parametrize("point", POINTS, ids=lambda p: f"{p[0]:g}Hz-{p[1] * 1e3:g}mm")
def test_force_matches_the_scipy_reference_within_a_tenth_of_a_percent(bmr, references, point):
    ref = references[point]
    res = hg.simulate(bmr, hg.Sine(*point), cycles=5, points_per_cycle=720)
    np.testing.assert_allclose(res.time, ref["time"], rtol=0, atol=1e-12)
    peak_to_peak = np.ptp(ref["force"][-721:])
    worst = np.max(np.abs(res.force - ref["force"]))
    assert worst <= 1e-3 * peak_to_peak, f"{worst:.2f} N against a {peak_to_peak:.0f} N loop"
    # The other traces follow the same states.
    p_scale = np.ptp(ref["p1"]) + np.ptp(ref["p2"])
    assert np.max(np.abs(res.p1 - ref["p1"])) <= 1e-3 * p_scale
    assert np.max(np.abs(res.p2 - ref["p2"])) <= 1e-3 * p_scale
    assert np.max(np.abs(res.x_float - ref["x_float"])) <= 1e-3 * np.ptp(ref["x_float"])
    assert np.max(np.abs(res.p_gas - ref["p_gas"])) <= 1e-3 * np.ptp(ref["p_gas"])


def test_the_headline_loop_is_the_one_model_md_reports(bmr):
    peaks = hg.simulate(bmr, hg.Sine(2.0, 0.025)).last_cycle().peaks()
    # docs/physics.md section 6: about -57.2 kN to -44.4 kN at 2 Hz / 25 mm.
    assert peaks["peak_force_compression"] == pytest.approx(-57.2e3, abs=100)
    assert peaks["peak_force_rebound"] == pytest.approx(-44.4e3, abs=100)


@pytest.mark.parametrize("method", ["rodas4", "rodas4p"])
def test_either_integrator_meets_the_reference_at_the_defaults(bmr, references, method):
    # The two coefficient sets of the same method, each against the SciPy
    # model: within 1e-4 of the loop at the defaults, with different steps.
    ref = references[(2.0, 0.025)]
    res = hg.simulate(bmr, hg.Sine(2.0, 0.025), solver=hg.SolverSettings(method=method))
    assert np.max(np.abs(res.force - ref["force"])) <= 1e-4 * np.ptp(ref["force"][-721:])
    other = hg.simulate(bmr, hg.Sine(2.0, 0.025), solver=hg.SolverSettings(method={"rodas4": "rodas4p", "rodas4p": "rodas4"}[method]))
    assert res.stats["accepted_steps"] != other.stats["accepted_steps"]


def test_tightening_the_tolerance_converges_onto_the_reference(bmr, references):
    ref = references[(2.0, 0.025)]
    errors = [
        np.max(np.abs(hg.simulate(bmr, hg.Sine(2.0, 0.025), solver=hg.SolverSettings(rtol=r, atol=r * 1e-2)).force - ref["force"]))
        for r in (1e-4, 1e-6, 1e-8)
    ]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.05  # newtons
