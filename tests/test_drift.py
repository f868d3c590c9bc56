"""The paper model's oil-mass drift (docs/physics.md section 6): measured in the
run and the run marked invalid once it moves the loop by more than 1 % of its
peak-to-peak force; checked against the drift worked out here from the traces."""

import numpy as np
import pytest

import hydrogas as hg


def _oil_volume(unit, r):
    """The chambers' oil as the volume it fills at the static pressure, from
    the pressures and the geometry: sum V_i exp((P_i - P_o) / beta)."""
    v = unit.values
    a1 = v["piston.area"] - v["piston.rod_area"]
    z = -r.displacement
    v1 = v["chambers.rebound_volume"] + a1 * z
    v2 = v["chambers.compression_volume"] - v["piston.area"] * z + v["floating_piston.area"] * r.x_float
    p0, beta = unit._core.static_pressure(), v["oil.bulk_modulus"]
    return v1 * np.exp((r.p1 - p0) / beta) + v2 * np.exp((r.p2 - p0) / beta)


def test_the_loop_moves_as_the_oil_lost_says_and_the_run_is_marked_when_it_passes_one_percent():
    unit = hg.load_unit("bmr")
    m = 360
    r = hg.simulate(unit, hg.Sine(3.0, 0.02), cycles=100, points_per_cycle=m)
    v = unit.values
    # Held still, an oil volume dV raises the pressure by dV / C (C the gas's and oil's
    # compliance) and moves the force -P A_r by -A_r dV / C.
    compliance = v["gas.volume"] / (v["gas.polytropic_index"] * v["gas.pressure"]) + (
        v["chambers.rebound_volume"] + v["chambers.compression_volume"]) / v["oil.bulk_modulus"]
    oil = _oil_volume(unit, r)
    cycle_mean = lambda x, k: x[k * m:(k + 1) * m].mean()  # noqa: E731
    shift = cycle_mean(r.force, 99) - cycle_mean(r.force, 1)
    predicted = -v["piston.rod_area"] / compliance * (cycle_mean(oil, 99) - cycle_mean(oil, 1))
    assert shift > 500 and predicted == pytest.approx(shift, rel=0.05)  # the loop moves up: oil is lost
    # The run is marked where the drift first passes 1 % of the peak-to-peak force.
    assert r.invalid["quantity"] == "oil_mass"
    span = np.ptp(r.force[: int(r.invalid["time"] * 3.0 * m) + 1])
    k = int(round(r.invalid["time"] * 3.0 * m))
    drift_then = -v["piston.rod_area"] / compliance * (oil[k] - oil[0])
    assert abs(drift_then) == pytest.approx(0.01 * span, rel=0.05)
    assert "extended model" in r.invalid_reason and "1 %" in r.invalid_reason


def test_valid_after_5_cycles_invalid_after_500_with_the_reason():
    unit = hg.load_unit("bmr")
    short = hg.simulate(unit, hg.Sine(3.0, 0.02), cycles=5)
    assert short.valid
    long = hg.simulate(unit, hg.Sine(3.0, 0.02), cycles=500, keep_cycles=1)
    assert not long.valid and long.invalid["quantity"] == "oil_mass"
    assert len(long) == 721 and long.first_cycle == 499
    assert hg.simulate(hg.load_unit("bmr-extended"), hg.Sine(3.0, 0.02), cycles=500, keep_cycles=1).valid


def test_keeping_the_last_cycle_gives_the_same_last_cycle():
    unit = hg.load_unit("bmr")
    whole = hg.simulate(unit, hg.Sine(2.0, 0.025), cycles=6, points_per_cycle=100).last_cycle()
    last = hg.simulate(unit, hg.Sine(2.0, 0.025), cycles=6, points_per_cycle=100, keep_cycles=1).last_cycle()
    for name in ("time", "force", "p1", "x_float"):
        np.testing.assert_array_equal(getattr(whole, name), getattr(last, name))
