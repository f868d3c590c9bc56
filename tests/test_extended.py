"""The extended model (docs/physics.md section 7): it reduces to the paper's, conserves
oil mass, never falls below the vapour pressure, and shows the asymmetry the
paper measured."""


import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hydrogas as hg

PLAN = [(f, a / 1000) for f in (1, 2, 3, 4, 5) for a in (10, 20, 30, 40, 50)]
PAPER_INVALID = {(3, 0.05), (4, 0.04), (4, 0.05), (5, 0.03), (5, 0.04), (5, 0.05)}


@pytest.fixture(scope="module")
def extended():
    return hg.load_unit("bmr-extended")


def third_cycle_gaps(bmr, beta):
    """Largest force gap (of the loop's peak-to-peak) and mean force gap (N) between the
    paper model and the extended one with neutral extras, third cycle, valid points."""
    paper_unit = bmr.with_overrides({"oil.bulk_modulus": beta})
    neutral = paper_unit.with_overrides({"model": "extended"})
    sines = [hg.Sine(f, a) for f, a in PLAN if (f, a) not in PAPER_INVALID]
    paper = hg.simulate_batch(paper_unit, sines, cycles=3)
    ext = hg.simulate_batch(neutral, sines, cycles=3)
    gaps, offsets = [], []
    for p, e in zip(paper, ext):
        d = e.last_cycle().force - p.last_cycle().force
        gaps.append(np.max(np.abs(d)) / np.ptp(p.last_cycle().force))
        offsets.append(abs(d.mean()))
    return max(gaps), max(offsets)


def test_with_neutral_extras_it_is_the_paper_model_but_for_the_paper_s_mass_loss(bmr):
    # The paper's volume balance loses oil mass at a rate proportional to 1/beta
    # (docs/physics.md section 6); the extended model does not. So the two must agree
    # once that loss is small, and their gap must shrink as 1/beta.
    gap_bmr, offset_bmr = third_cycle_gaps(bmr, 1.3e9)
    gap_stiff, offset_stiff = third_cycle_gaps(bmr, 1.3e10)
    assert gap_stiff <= 2e-3, gap_stiff
    assert 8 < offset_bmr / offset_stiff < 12, (offset_bmr, offset_stiff)
    assert gap_bmr < 1.2e-2


def liquid_specific_volume(p, unit):
    """The oil's state equation written out again (components/oil.rs's docstring):
    the liquid's volume linear in pressure about the static state, plus free air."""
    rho, beta = unit["oil.density"], unit["oil.bulk_modulus"]
    ps = unit["gas.pressure"] + unit["floating_piston.mass"] * unit["gravity"] / unit["floating_piston.area"]
    alpha, n = unit["oil.air_fraction"], unit["oil.air_polytropic_index"]
    patm, pv = unit["oil.atmospheric_pressure"], unit["oil.vapour_pressure"]
    liquid = (1 - (p - ps) / beta) / rho
    c_a = alpha / (1 - alpha) * (1 - (patm - ps) / beta) / rho
    return liquid + c_a * ((patm - pv) / (p - pv)) ** (1 / n)


def oil_mass(res, unit):
    z = -res.displacement
    a1 = unit["piston.area"] - unit["piston.rod_area"]
    v1 = unit["chambers.rebound_volume"] + a1 * z
    v2 = unit["chambers.compression_volume"] - unit["piston.area"] * z + unit["floating_piston.area"] * res.x_float
    return v1 / liquid_specific_volume(res.p1, unit) + v2 / liquid_specific_volume(res.p2, unit)


def test_oil_mass_is_conserved_over_a_hundred_cycles_and_the_cycle_settles(extended):
    res = hg.simulate(extended, hg.Sine(3.0, 0.04), cycles=100, points_per_cycle=120)
    mass = oil_mass(res, extended)
    assert np.max(np.abs(mass / mass[0] - 1)) <= 1e-12
    peaks = [res.cycle(k).force.min() for k in range(100)]
    change = np.abs(np.diff(peaks)) / np.abs(peaks[1:])
    assert np.all(change[5:] < 1e-4), change[:10]


def test_the_paper_model_loses_mass_where_the_extended_does_not(bmr):
    # docs/physics.md section 6: the paper's mean pressure drifts ~1.8 kPa a cycle at 2 Hz / 25 mm.
    res = hg.simulate(bmr, hg.Sine(2.0, 0.025), cycles=10, points_per_cycle=200)
    drift = (res.cycle(9).p1.mean() - res.cycle(1).p1.mean()) / 8
    assert -3e3 < drift < -1e3


def test_no_pressure_below_the_vapour_pressure_over_the_paper_plan(extended):
    plan = hg.run_test_plan(extended, hg.TestPlan())
    pv = extended["oil.vapour_pressure"]
    assert plan.summary["valid"].all()
    assert (plan.summary[["min_p1", "min_p2"]] > pv).all().all()
    for r in plan.results:
        assert np.all(np.isfinite(r.force)) and min(r.p1.min(), r.p2.min()) > pv


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    air=st.floats(1e-3, 0.05),
    vapour=st.floats(0.0, 5e3),
    orifice_scale=st.floats(0.3, 3.0),
    gas_pressure=st.floats(4e6, 16e6),
    frequency=st.floats(0.5, 8.0),
    travel=st.floats(0.05, 0.6),
)
def test_random_units_and_sines_never_cross_the_floor(extended, air, vapour, orifice_scale, gas_pressure, frequency, travel):
    unit = extended.with_overrides({
        "oil.air_fraction": air, "oil.vapour_pressure": vapour,
        "orifice.area": extended["orifice.area"] * orifice_scale, "gas.pressure": gas_pressure,
    })
    lo, hi = unit.stroke()
    amplitude = travel * min(-lo, hi, 0.1)
    res = hg.simulate(unit, hg.Sine(frequency, amplitude), cycles=2, points_per_cycle=90,
                      solver=hg.SolverSettings(step_budget=400_000))
    assert np.all(np.isfinite(res.force)) and np.all(np.isfinite(res.p1))
    assert min(res.p1.min(), res.p2.min()) > vapour
    assert res.valid


def test_rebound_damping_exceeds_compression_damping_at_5hz_50mm(extended, bmr):
    ext = hg.simulate(extended, hg.Sine(5.0, 0.05)).last_cycle().peaks()
    assert ext["peak_damping_force_rebound"] > 1.5 * -ext["peak_damping_force_compression"]
    # The paper model, symmetric, cannot show it.
    paper = hg.simulate(bmr, hg.Sine(5.0, 0.05)).last_cycle().peaks()
    assert paper["peak_damping_force_rebound"] < 1.1 * -paper["peak_damping_force_compression"]


def test_work_done_on_the_unit_is_the_energy_dissipated(extended):
    for f, a in [(3.0, 0.04), (5.0, 0.05)]:
        c = hg.simulate(extended, hg.Sine(f, a), cycles=6, points_per_cycle=4000).last_cycle()
        work = np.trapezoid(c.force * c.velocity, c.time)
        loss = np.trapezoid(c.power_loss, c.time)
        assert work == pytest.approx(loss, rel=1e-3), (f, a, work, loss)


def with_valve(unit, **valve):
    return unit.with_overrides({f"valve.v.{k}": v for k, v in valve.items()})


def test_a_blow_off_valve_flattens_the_rebound_damping(extended):
    valved = with_valve(extended, direction="rebound", area="40 mm^2", cracking_pressure="3 MPa", full_open_pressure="4 MPa")
    amplitudes = [0.02, 0.03, 0.04, 0.05]
    def rebound_peaks(unit):
        runs = hg.simulate_batch(unit, [hg.Sine(4.0, a) for a in amplitudes], cycles=4)
        return np.array([(r.last_cycle().peaks()["peak_velocity_rebound"], r.last_cycle().peaks()["peak_damping_force_rebound"]) for r in runs])
    plain, capped = rebound_peaks(extended), rebound_peaks(valved)
    slope_plain = np.diff(plain[:, 1]) / np.diff(plain[:, 0])
    slope_capped = np.diff(capped[:, 1]) / np.diff(capped[:, 0])
    # Past cracking the force hardly rises: flat, where the orifice alone is parabolic.
    assert np.all(np.diff(slope_plain) > 0)
    assert slope_capped[-1] < 0.25 * slope_plain[-1]
    assert capped[-1, 1] < 0.5 * plain[-1, 1]


def test_a_compression_check_valve_leaves_rebound_alone(extended):
    valved = with_valve(extended, direction="compression", area="20 mm^2", cracking_pressure="10 kPa", full_open_pressure="50 kPa")
    plain = hg.simulate(extended, hg.Sine(3.0, 0.03)).last_cycle().peaks()
    checked = hg.simulate(valved, hg.Sine(3.0, 0.03)).last_cycle().peaks()
    # It opens in compression (less damping there) and stays shut in rebound.
    assert -checked["peak_damping_force_compression"] < 0.5 * -plain["peak_damping_force_compression"]
    assert checked["peak_damping_force_rebound"] == pytest.approx(plain["peak_damping_force_rebound"], rel=0.05)


@pytest.mark.parametrize(
    "key, value, says",
    [
        ("oil.air_fraction", -0.01, "must lie in"),
        ("oil.air_fraction", 0.7, "must lie in"),
        ("oil.air_polytropic_index", 2.0, "must lie in"),
        ("oil.vapour_pressure", "-1 kPa", "must not be negative"),
        ("oil.vapour_pressure", "2 bar", "below the atmospheric"),
        ("oil.atmospheric_pressure", 0, "must be positive"),
        ("oil.kinematic_viscosity", 0, "must be positive"),
        ("orifice.critical_reynolds", -1, "must not be negative"),
        ("end_stop.compression_travel", 0, "must be positive"),
        ("end_stop.stiffness", -5, "must not be negative"),
        ("end_stop.damping", "nan N*s/m^2", "finite"),
        ("valve.v.direction", "sideways", "must be \"compression\" or \"rebound\""),
        ("valve.v.colour", 1, "unknown parameter"),
    ],
)
def test_every_new_parameter_is_checked_with_a_one_line_error(extended, key, value, says):
    with pytest.raises(hg.ParameterError) as err:
        extended.with_overrides({key: value})
    assert key in str(err.value) and says in str(err.value) and "\n" not in str(err.value)


def test_valve_relations_and_model_boundaries_are_checked(extended, bmr):
    with pytest.raises(hg.ParameterError, match="valve.v.full_open_pressure': missing"):
        with_valve(extended, direction="rebound", area="1 mm^2")
    with pytest.raises(hg.ParameterError, match="must be above the cracking pressure"):
        with_valve(extended, direction="rebound", area="1 mm^2", cracking_pressure="2 MPa", full_open_pressure="1 MPa")
    with pytest.raises(hg.ParameterError, match="leak_fraction"):
        with_valve(extended, direction="rebound", area="1 mm^2", full_open_pressure="1 MPa", leak_fraction=1.5)
    with pytest.raises(hg.ParameterError, match="end_stop.stiffness"):
        bmr.with_overrides({"model": "extended", "end_stop.rebound_travel": "0.1 m"})
    with pytest.raises(hg.ParameterError, match="valid only in the extended model"):
        bmr.with_overrides({"oil.air_fraction": 0.01})


def test_a_unit_with_valves_writes_and_reads_back(tmp_path, extended):
    valved = with_valve(extended, direction="rebound", area="40 mm^2", cracking_pressure="3 MPa", full_open_pressure="4 MPa")
    path = tmp_path / "valved.toml"
    path.write_text(valved.to_toml())
    again = hg.load_unit(path)
    assert dict(again.values) == dict(valved.values) and again.model == "extended"
