"""The thermal and real gas models: real-gas nitrogen against CoolProp (an
independent implementation of the reference equation), the energy equation
against CoolProp's isentrope, and the models inside the units."""

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hydrogas as hg
from hydrogas import _core, gas_spring

import CoolProp.CoolProp as CP  # noqa: E402  (a test dependency, installed by the Makefile)

PRESSURES = np.array([1, 2, 5, 10, 20, 30, 40, 50, 60]) * 1e6
TEMPERATURES = np.array([220, 250, 273.15, 300, 330, 370, 410, 450.0])
R = 8.31451 / 0.02801348


def coolprop(output, a, av, b, bv):
    return np.array([CP.PropsSI(output, a, x, b, y, "Nitrogen") for x, y in zip(np.ravel(av), np.ravel(bv))])


@pytest.fixture(scope="module")
def grid():
    p, t = (g.ravel() for g in np.meshgrid(PRESSURES, TEMPERATURES))
    rho = coolprop("D", "P", p, "T", t)
    return p, t, rho, _core.nitrogen_properties(rho, t)


def test_pressure_from_density_and_temperature_matches_coolprop(grid):
    p, t, rho, ours = grid
    # The issue asks for 0.5 %. The gap left, 2.4e-7 at 60 MPa, is CoolProp's
    # reducing density carrying digits past the paper's 11.1839 mol/dm^3: with
    # CoolProp's digits the core agrees to 1e-8 (tried once by hand).
    assert np.max(np.abs(ours["pressure"] / p - 1)) < 5e-7
    assert np.max(np.abs(ours["table_pressure"] / p - 1)) < 5e-7


def test_internal_energy_differences_and_heat_capacity_match_coolprop(grid):
    p, t, rho, ours = grid
    u_cp = coolprop("UMASS", "P", p, "T", t)
    # Differences between every state and the 10 MPa / 300 K one, where they are not small.
    ref = int(np.flatnonzero((p == 10e6) & (t == 300.0))[0])
    du_ours, du_cp = ours["internal_energy"] - ours["internal_energy"][ref], u_cp - u_cp[ref]
    big = np.abs(du_cp) > 1e3
    assert big.sum() > 60
    assert np.max(np.abs(du_ours[big] / du_cp[big] - 1)) < 1e-5  # the issue asks for 1 %
    cv_cp = coolprop("CVMASS", "P", p, "T", t)
    assert np.max(np.abs(ours["cv"] / cv_cp - 1)) < 1e-7
    assert np.max(np.abs(ours["table_cv"] / cv_cp - 1)) < 1e-7


def test_the_ideal_gas_holds_at_1_mpa_and_fails_at_40_mpa():
    for p, t, agrees in [(1e6, 300.0, True), (40e6, 300.0, False)]:
        rho = CP.PropsSI("D", "P", p, "T", t, "Nitrogen")
        real = _core.nitrogen_properties(np.array([rho]), np.array([t]))["pressure"][0]
        gap = abs(rho * R * t / real - 1)
        assert (gap < 5e-3) == agrees, (p, gap)
    assert gap > 0.15  # at 40 MPa the ideal gas is 20 % low


def test_the_adiabatic_real_charge_follows_coolprop_s_isentrope(bmr):
    # The energy equation with no heat exchange must keep the entropy: the
    # compressed state is the one of the same entropy at the new density.
    unit = bmr.with_overrides({"gas.pressure": "30 MPa"})
    a, t0 = 0.05, 293.15
    loop = gas_spring.gas_loop(unit, 1.0, a, math.inf, gamma=None, temperature=t0, cycles=1, points_per_cycle=400)
    rho0 = CP.PropsSI("D", "P", 30e6, "T", t0, "Nitrogen")
    s0 = CP.PropsSI("SMASS", "P", 30e6, "T", t0, "Nitrogen")
    mass = rho0 * unit["gas.volume"]
    for k in (100, 300):  # most compressed and most expanded
        rho = mass / (unit["gas.volume"] + unit["piston.rod_area"] * loop["displacement"][k])
        assert loop["temperature"][k] == pytest.approx(CP.PropsSI("T", "D", rho, "SMASS", s0, "Nitrogen"), rel=1e-6)
        assert loop["pressure"][k] == pytest.approx(CP.PropsSI("P", "D", rho, "SMASS", s0, "Nitrogen"), rel=1e-6)


def _unit(model, gas, **extra):
    base = "bmr" if model == "paper" else "bmr-extended"
    return hg.load_unit(base, overrides={"gas.model": gas, **extra})


@pytest.mark.parametrize("model, beta, bound", [("extended", "1.3e9 Pa", 1e-6), ("paper", "1.3e11 Pa", 5e-4)])
@pytest.mark.parametrize("gas", ["thermal", "real"])
def test_work_done_on_a_thermal_unit_equals_its_losses_and_the_heat_it_gives_the_wall(model, beta, bound, gas):
    # The extended model conserves oil mass and closes the balance to 2e-9. The
    # paper model loses oil mass (docs/physics.md section 6): its gap is 6.5e-3 at the
    # BMR's own bulk modulus and falls as 1/beta (6.5e-4, 6.5e-5 at 10x, 100x).
    unit = _unit(model, gas, **{"gas.time_constant": "0.05 s", "oil.bulk_modulus": beta})
    c = hg.simulate(unit, hg.Sine(2.0, 0.03), cycles=6, points_per_cycle=4000,
                    solver=hg.SolverSettings(rtol=1e-8, atol=1e-10)).last_cycle()
    work = np.trapezoid(c.force * c.velocity, c.time)  # tension times extension speed
    losses = np.trapezoid(c.power_loss, c.time)
    assert work > 0
    assert work == pytest.approx(losses, rel=bound)
    assert np.ptp(c.gas_temperature) > 10.0  # the charge warms in compression and cools in extension


def test_a_periodic_ideal_charge_keeps_the_mean_of_the_wall_over_its_temperature_at_one():
    # d(ln T)/dt = -(gamma - 1) d(ln V)/dt + (T_w / T - 1) / tau: over a
    # period the logs return, so the mean of T_w / T is 1 (and, by Jensen,
    # the mean temperature sits above the wall's).
    unit = _unit("extended", "thermal", **{"gas.time_constant": "0.05 s"})
    # At rtol 1e-8 (the defaults' temperature drifts 1e-5 K a cycle, which
    # moves this mean by 1e-8; at 1e-8 it is 2.5e-12 from one).
    c = hg.simulate(unit, hg.Sine(2.0, 0.03), cycles=8, points_per_cycle=4000,
                    solver=hg.SolverSettings(rtol=1e-8, atol=1e-10)).last_cycle()
    mean = np.trapezoid(293.15 / c.gas_temperature, c.time) / (c.time[-1] - c.time[0])
    assert mean == pytest.approx(1.0, abs=1e-10)
    assert np.mean(c.gas_temperature) > 293.15


def test_heat_exchange_adds_loop_area_between_the_isothermal_and_adiabatic_limits():
    def energy(tau):
        c = hg.simulate(_unit("paper", "thermal", **{"gas.time_constant": tau}), hg.Sine(1.0, 0.03)).last_cycle()
        return np.trapezoid(c.force * c.velocity, c.time)

    fast, slow, mid = energy("1 us"), energy(math.inf), energy(1 / (2 * math.pi))
    assert mid > 1.02 * max(fast, slow)  # thermal damping at omega tau = 1


def test_a_thermal_run_reports_the_gas_temperature_in_its_csv(tmp_path):
    res = hg.simulate(_unit("paper", "real"), hg.Sine(2.0, 0.02), cycles=2, points_per_cycle=50)
    res.to_csv(tmp_path / "r.csv")
    header = next(line for line in (tmp_path / "r.csv").read_text().splitlines() if not line.startswith("#"))
    assert header == ",".join(hg.COLUMNS) + ",gas_temperature"
    assert hg.load_table(tmp_path / "r.csv").attrs["units"]["gas_temperature"] == "K"
    assert res.gas_temperature[0] == pytest.approx(293.15)
    polytropic = hg.simulate(hg.load_unit("bmr"), hg.Sine(2.0, 0.02), cycles=2, points_per_cycle=50)
    assert "gas_temperature" not in polytropic.to_pandas().columns


def test_the_gas_model_round_trips_through_a_parameter_file(tmp_path):
    unit = _unit("extended", "thermal", **{"gas.time_constant": "2 s", "gas.temperature": "310 K"})
    path = tmp_path / "u.toml"
    path.write_text(unit.to_toml())
    back = hg.load_unit(path)
    assert (back.model, back.gas) == ("extended", "thermal")
    assert back["gas.time_constant"] == 2.0 and back["gas.temperature"] == 310.0


def test_a_file_of_a_thermal_unit_needs_no_polytropic_index(tmp_path):
    text = hg.load_unit("bmr").to_toml().replace("polytropic_index = 1.35\n", 'model = "real"\ntemperature = "20 degC"\n')
    path = tmp_path / "real.toml"
    path.write_text(text)
    unit = hg.load_unit(path)
    assert unit.gas == "real" and unit["gas.temperature"] == pytest.approx(293.15)


@pytest.mark.parametrize(
    "overrides, says",
    [({"gas.model": "thermal", "gas.time_constant": "1 s", "gas.temperature": "-5 K"}, "'gas.temperature': must be positive"),
     ({"gas.model": "real", "gas.temperature": "100 K"}, "'gas.temperature': must lie in \\[200, 700\\] K"),
     ({"gas.model": "real", "gas.pressure": "300 MPa"}, "'gas.pressure': must lie in"),
     ({"gas.model": "thermal", "gas.time_constant": "0 s"}, "'gas.time_constant': must be positive"),
     ({"gas.model": "thermal"}, "'gas.time_constant': missing"),
     ({"gas.model": "isentropic"}, "unknown gas model 'isentropic'"),
     ({"gas.time_constant": "1 s"}, "belongs to gas.model"),
     ({"gas.model": "real", "gas.heat_capacity_ratio": 1.3}, "equation of state")],
)
def test_bad_gas_input_gets_a_one_line_error(overrides, says):
    with pytest.raises(hg.ParameterError, match=says) as err:
        hg.load_unit("bmr", overrides=overrides)
    assert "\n" not in str(err.value)


def test_the_cli_names_a_bad_gas_key_in_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "hydrogas", "simulate", "--set", "gas.model=real", "--set", "gas.temperature=90 K",
                        "--frequency", "2", "--amplitude", "20 mm", "--output", str(tmp_path / "x.csv")],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "gas.temperature" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()


def test_the_gas_spring_command_runs_real_nitrogen(tmp_path):
    r = subprocess.run([sys.executable, "-m", "hydrogas", "gas-spring", "--real-gas", "--output", str(tmp_path / "g")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "rate" in r.stdout and (tmp_path / "g" / "gas_spring_loops.png").exists()


def _slow_records(truth):
    rng = np.random.default_rng(5)
    records = []
    for f in (0.2, 0.5, 1.0):
        r = hg.simulate(truth, hg.Sine(f, 0.03), cycles=3, points_per_cycle=400)
        noise = rng.normal(0.0, 0.01 * np.ptp(r.force), len(r.force))  # a 1 % load cell
        records.append(hg.RigRecord(r.time, r.displacement, r.force + noise))
    return records


def test_the_thermal_time_constant_is_identified_from_rig_records():
    truth = _unit("paper", "thermal", **{"gas.time_constant": "0.3 s"})
    start = truth.with_overrides({"gas.time_constant": "0.8 s"})
    result = hg.fit(start, _slow_records(truth), ["gas.time_constant"], fit_sensor_scale=False)
    e = result.estimate("gas.time_constant")
    assert e.value == pytest.approx(0.3, rel=0.02) and e.low < 0.3 < e.high and e.high - e.low < 0.03
    assert not result.warnings


def test_a_fit_that_stops_at_a_bound_says_so():
    truth = _unit("paper", "thermal", **{"gas.time_constant": "0.3 s"})
    start = truth.with_overrides({"gas.time_constant": "1 s"})  # default bounds 1/3 to 3 s: the truth lies outside
    result = hg.fit(start, _slow_records(truth), ["gas.time_constant"], fit_sensor_scale=False)
    assert result.estimate("gas.time_constant").value == pytest.approx(1 / 3, rel=1e-6)
    assert any("lower bound" in w and "gas.time_constant" in w for w in result.warnings)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    model=st.sampled_from(["paper", "extended"]),
    gas=st.sampled_from(["thermal", "real"]),
    log_tau=st.floats(-4.0, 1.0),
    temperature=st.floats(220.0, 420.0),
    wall=st.floats(220.0, 420.0),
    pressure=st.floats(2e6, 40e6),
    frequency=st.floats(0.1, 8.0),
    amplitude=st.floats(1e-3, 0.06),
)
def test_random_thermal_units_run_to_finite_answers(model, gas, log_tau, temperature, wall, pressure, frequency, amplitude):
    # 60 such cases were tried once by hand: no failure, no NaN.
    unit = _unit(model, gas, **{"gas.time_constant": 10.0**log_tau, "gas.temperature": temperature,
                                "gas.wall_temperature": wall, "gas.pressure": pressure})
    r = hg.simulate(unit, hg.Sine(frequency, amplitude), cycles=2, points_per_cycle=60)
    assert all(np.all(np.isfinite(v)) for v in r.data.values())
    # The charge stays between the coldest and hottest an adiabat from either end could take it.
    v0, ar = unit["gas.volume"], unit["piston.rod_area"]
    squeeze = (v0 + ar * amplitude * 1.5) / (v0 - ar * amplitude * 1.5)
    lo, hi = min(temperature, wall) / squeeze**0.7, max(temperature, wall) * squeeze**0.7
    assert lo < r.gas_temperature.min() and r.gas_temperature.max() < hi


@pytest.mark.parametrize("model", ["paper", "extended"])
def test_a_thermal_unit_held_off_centre_holds_its_static_force(model):
    # Off mid-stroke the run starts from the static state there: the charge at the
    # wall's temperature on its isotherm, which is what `static_force` gives.
    unit = _unit(model, "real", **{"gas.time_constant": "0.5 s", "gas.temperature": "300 K"})
    t = np.linspace(0.0, 1.0, 101)
    r = hg.simulate(unit, hg.Tabulated(t, np.full_like(t, -0.03)), times=t)
    assert np.max(np.abs(r.force / unit.static_force(-0.03) - 1)) < 1e-9
    assert np.all(np.abs(r.gas_temperature - 300.0) < 1e-9)
