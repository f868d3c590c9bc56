"""Rig data as rigs write it (issue 16): a noisy displacement channel, a lag
between the channels, a random-road drive; the records made from the
independent SciPy model by the project's generator (tests/rig_cases.py).

The full coverage study (20 noise draws of the nine records) and the 30 s road
fit's timing run in benchmarks/rig_validation.py; here a smaller coverage study
(three records, six draws) runs as a test."""

import numpy as np
import pytest

import hydrogas as hg
import rig_cases as rc


@pytest.fixture(scope="module")
def nine():
    return rc.nine_records(seed=0)


def test_the_motion_estimate_removes_the_lvdt_noise_and_nothing_else(nine):
    for rec, (f, a) in zip(nine, rc.POINTS):
        est = hg.estimate_motion(rec.time, rec.displacement)
        assert est.kind == "harmonic" and est.frequency == pytest.approx(f, rel=1e-4)
        assert est.noise == pytest.approx(10e-6, rel=0.1)  # what was added, and reported
        truth = rc.SCALE * a * np.sin(2 * np.pi * f * (rec.time - 0.37))
        assert np.sqrt(np.mean((est.at(rec.time) - truth) ** 2)) < 1.5e-6
        v = rc.SCALE * a * 2 * np.pi * f * np.cos(2 * np.pi * f * (rec.time - 0.37))
        assert np.max(np.abs(est.velocity_at(rec.time) - v)) < 2e-3 * np.max(np.abs(v))
    # The channel's own noise level, measured without any model.
    assert hg.rig.noise_level(nine[4].displacement) == pytest.approx(10e-6, rel=0.15)


def test_three_parameters_come_back_from_nine_noisy_records(nine):
    calls = []
    result = hg.fit(rc.start_unit(), nine, rc.PARAMS, progress=calls.append)
    # The progress count is the evaluations made (each simulates every record once).
    assert calls == list(range(1, result.evaluations + 1))
    errors = rc.relative_errors(result)
    assert all(abs(e) < 0.03 for e in errors.values()), errors
    assert all(rc.covers(result).values()), result.estimates
    assert all(p.motion.kind == "harmonic" for p in result.plans)
    # White force noise leaves white residuals.
    assert max(abs(a) for a in result.residual_autocorrelation) < 0.15
    assert result.valid and not result.warnings


def test_the_intervals_cover_the_truth_over_noise_draws():
    """Six draws of three records; the nine-record, twenty-draw study is benchmarks/rig_validation.py."""
    points = [(1.0, 0.02), (2.0, 0.03), (3.0, 0.02)]
    jac, boot = [], []
    for seed in range(6):
        records = rc.nine_records(seed=100 + seed, points=points)
        result = hg.fit(rc.start_unit(), records, rc.PARAMS, intervals="bootstrap", resamples=200, seed=seed)
        boot.append(all(rc.covers(result).values()))
        jac.append(all(rc.covers(result, "jacobian").values()))
        assert result.bootstrap_samples.shape == (200, 4)
    # Four parameters each at 95 %: at least five of six draws hold every truth.
    assert sum(jac) >= 5 and sum(boot) >= 5, (jac, boot)


def test_a_4_ms_channel_lag_is_found(bmr):
    rec = rc.sine_record(2.0, 0.02, seed=5, lag=0.004)
    c = hg.compare(bmr, rec, lag="auto", displacement_scale=rc.SCALE)
    assert c.metrics["lag"] == pytest.approx(0.004, abs=0.5e-3)
    # Without removing it the lag is still reported, and the error is larger.
    plain = hg.compare(bmr, rec, displacement_scale=rc.SCALE)
    assert plain.metrics["lag_estimated"] == pytest.approx(0.004, abs=0.5e-3)
    assert plain.metrics["nrms_force_error"] > 1.2 * c.metrics["nrms_force_error"]
    # Fitted alongside the parameters, from a wrong unit.
    records = [rc.sine_record(f, a, seed=20 + i, lag=0.004) for i, (f, a) in enumerate([(1.0, 0.02), (2.0, 0.03), (3.0, 0.02)])]
    result = hg.fit(rc.start_unit(), records, rc.PARAMS, lag="fit")
    assert result.estimate("rig.lag").value == pytest.approx(0.004, abs=0.5e-3)
    assert result.lag == result.estimate("rig.lag").value
    errors = rc.relative_errors(result)
    assert abs(errors["orifice.discharge_coefficient"]) < 0.03 and abs(errors["gas.pressure"]) < 0.03
    # A lag and the oil's compliance both delay the force: fitted together from three
    # records the bulk modulus is known less well, and its interval says so.
    assert all(rc.covers(result).values())


def test_a_random_road_drive_is_fitted_over_its_whole_length():
    rec = rc.road_record()
    est = hg.estimate_motion(rec.time, rec.displacement)
    assert est.kind == "smooth" and est.noise == pytest.approx(10e-6, rel=0.15)
    result = hg.fit(rc.start_unit(), [rec], rc.PARAMS)
    assert result.plans[0].window == (rec.time[0], rec.time[-1]) and result.plans[0].cycles == 0
    errors = rc.relative_errors(result)
    assert all(abs(e) < 0.03 for e in errors.values()), errors
    c = hg.compare(result.unit, rec, displacement_scale=result.displacement_scale, solver=result.solver)
    assert c.metrics["steady_cycles"] == 0 and np.isnan(c.metrics["energy_per_cycle_measured"])
    assert c.metrics["energy_simulated"] == pytest.approx(c.metrics["energy_measured"], rel=0.02)
    assert c.metrics["nrms_force_error"] == pytest.approx(result.rms_after[0], rel=1e-6)


def test_a_user_window_limits_the_comparison(bmr):
    rec = rc.road_record()
    c = hg.compare(bmr, rec, window=(5.0, 10.0), displacement_scale=rc.SCALE)
    assert c.window == (5.0, 10.0) and c.steady.sum() == pytest.approx(5 * 512, abs=2)
    with pytest.raises(hg.HydrogasError, match="leaves the record"):
        hg.compare(bmr, rec, window=(5.0, 50.0))
