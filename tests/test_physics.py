"""Physics checks against closed forms and conservation laws."""

import numpy as np
import pytest

import hydrogas as hg
from reference.scipy_model import static_force_incompressible


def test_zero_amplitude_holds_the_static_load_exactly(bmr):
    res = hg.simulate(bmr, hg.Sine(2.0, 0.0), cycles=3, points_per_cycle=90)
    expected = -(bmr["gas.pressure"] + bmr["floating_piston.mass"] * bmr["gravity"] / bmr["floating_piston.area"]) * bmr["piston.rod_area"]
    assert np.max(np.abs(res.force / expected - 1)) <= 1e-9
    assert np.max(np.abs(res.damping_force)) <= 1e-9 * abs(expected)


def test_static_curve_is_the_polytropic_gas_spring_when_oil_is_stiff():
    # The core solves the compressible equilibrium; with a very stiff oil it
    # must reduce to the closed form of the gas spring.
    stiff = hg.load_unit("bmr", overrides={"oil.bulk_modulus": 1e15})
    s = np.linspace(-0.05, 0.05, 101)
    closed = static_force_incompressible(dict(stiff.values), s)
    curve = hg.static_curve(stiff, s)
    assert np.max(np.abs(curve.force / closed - 1)) <= 1e-3
    assert np.max(np.abs(curve.force / closed - 1)) <= 1e-7  # what is left is beta = 1e15 itself


def test_static_curve_with_real_oil_sits_within_half_a_percent_of_the_gas_spring(bmr):
    # The oil column in series softens the spring by beta-relative amounts only.
    s = np.linspace(-0.05, 0.05, 101)
    closed = static_force_incompressible(dict(bmr.values), s)
    force = hg.static_curve(bmr, s).force
    deviation = np.abs(force / closed - 1)
    assert deviation.max() <= 5e-3
    assert deviation[0] > 1e-3  # the effect exists at 50 mm compression


def test_a_very_slow_stroke_follows_the_static_curve(bmr):
    # At 0.02 Hz the dynamic model passes through its static states: an
    # independent check of the static equilibrium the core solves.
    res = hg.simulate(bmr, hg.Sine(0.02, 0.04), cycles=2, points_per_cycle=200).last_cycle()
    static = hg.static_curve(bmr, res.displacement).force
    assert np.max(np.abs(res.force - static)) <= 2e-4 * np.ptp(static)


def test_static_curve_rate_and_energy(bmr):
    curve = hg.static_curve(bmr, [0.0, -0.05])
    p = bmr.values
    # docs/physics.md section 6: mid-stroke rate ~ kappa P A_r^2 / V_o, softened slightly by the oil.
    rate = p["gas.polytropic_index"] * p["gas.pressure"] * p["piston.rod_area"] ** 2 / p["gas.volume"]
    assert curve.stiffness[0] == pytest.approx(rate, rel=0.02)
    assert curve.stiffness[0] < rate
    # Work to 50 mm compression is the integral of the compressive force over the travel.
    z = np.linspace(0, 0.05, 20001)
    work = np.trapezoid(-bmr.static_force(-z), z)
    assert curve.energy[1] == pytest.approx(work, rel=1e-6)


def test_work_done_on_the_unit_equals_the_energy_dissipated(bmr):
    # Over a steady cycle: the work of the compressive force on the travel
    # equals what the orifice and the two frictions dissipate.
    for f, a in [(2.0, 0.025), (4.0, 0.03)]:
        c = hg.simulate(bmr, hg.Sine(f, a), cycles=5, points_per_cycle=4000).last_cycle()
        t = c.time
        zd = -c.velocity
        compressive = -c.force
        work = np.trapezoid(compressive * zd, t)
        orifice = np.trapezoid(c.flow * (c.p2 - c.p1), t)
        friction = np.trapezoid(bmr["piston.friction"] * zd**2 + bmr["floating_piston.friction"] * c.v_float**2, t)
        assert work > 0
        assert work == pytest.approx(orifice + friction, rel=5e-3), (f, a, work, orifice, friction)


def test_rebound_chamber_pressure_goes_below_zero_where_model_md_says(bmr):
    # docs/physics.md section 6: the paper model leaves its validity at 5 Hz / 50 mm (about -21 MPa).
    res = hg.simulate(bmr, hg.Sine(5.0, 0.05))
    assert res.p1.min() == pytest.approx(-21e6, abs=1.5e6)
    assert hg.simulate(bmr, hg.Sine(2.0, 0.025)).p1.min() > 0
