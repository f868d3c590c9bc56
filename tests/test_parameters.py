"""Parameter files, units and the one-line errors of bad input."""

import numpy as np
import pytest

import hydrogas as hg
from reference.scipy_model import BMR


@pytest.mark.parametrize("name", hg.available_units())
def test_every_shipped_unit_loads_and_runs(name):
    unit = hg.load_unit(name)
    res = hg.simulate(unit, hg.Sine(2.0, 0.01), cycles=2, points_per_cycle=60)
    assert np.all(np.isfinite(res.force))


def test_the_bmr_file_holds_model_md_table_one(bmr):
    assert set(bmr.values) == set(BMR)
    for key, value in BMR.items():
        assert bmr[key] == pytest.approx(value, rel=1e-12), key
    assert bmr.model == "paper"


def test_units_are_converted_to_si():
    unit = hg.load_unit("bmr", overrides={"gas.pressure": "120 bar", "gas.volume": "1.2 L", "chambers.rebound_volume": "520 cm^3"})
    assert unit["gas.pressure"] == pytest.approx(12e6)
    assert unit["gas.volume"] == pytest.approx(1.2e-3)
    assert unit["chambers.rebound_volume"] == pytest.approx(5.2e-4)
    assert hg.Sine("2 Hz", "25 mm").amplitude == pytest.approx(0.025)


def test_a_written_unit_reads_back_the_same(tmp_path, bmr):
    path = tmp_path / "mine.toml"
    path.write_text(bmr.with_overrides({"oil.density": "860 kg/m^3"}).to_toml())
    again = hg.load_unit(path)
    assert again["oil.density"] == 860
    assert {k: v for k, v in again.values.items() if k != "oil.density"} == {k: v for k, v in bmr.values.items() if k != "oil.density"}


@pytest.mark.parametrize(
    "key, value, says",
    [
        ("oil.densty", 860, "did you mean 'oil.density'"),
        ("orifice.area", -1e-5, "must be positive"),
        ("orifice.area", "nan m^2", "finite"),
        ("gas.volume", 0, "must be positive"),
        ("floating_piston.mass", 0, "must be positive"),
        ("gas.pressure", "-3 MPa", "must be positive"),
        ("oil.density", float("inf"), "finite"),
        ("piston.rod_area", "0.008 m^2", "must be below piston.area"),
        ("gas.pressure", "12 kg", "not in units of Pa"),
        ("gas.pressure", "12 zorks", "cannot read"),
        ("orifice.count", 1.5, "whole number"),
        ("gas.polytropic_index", 2.0, "must lie in"),
        ("orifice.discharge_coefficient", True, "expected a number"),
    ],
)
def test_bad_overrides_name_the_key_and_the_reason(key, value, says):
    with pytest.raises(hg.ParameterError) as err:
        hg.load_unit("bmr", overrides={key: value})
    message = str(err.value)
    assert key in message and says in message and "\n" not in message


def _bmr_text():
    from importlib import resources

    return (resources.files("hydrogas") / "data" / "bmr.toml").read_text()


def test_a_bad_value_in_a_file_points_at_its_line(tmp_path):
    text = _bmr_text().replace('volume = "0.001351 m^3"', 'volume = "-0.001351 m^3"')
    path = tmp_path / "bad.toml"
    path.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "-0.001351" in l)
    with pytest.raises(hg.ParameterError, match=rf"bad.toml:{line}: parameter 'gas.volume': must be positive"):
        hg.load_unit(path)


def test_missing_unknown_and_malformed_files(tmp_path):
    missing = tmp_path / "missing.toml"
    missing.write_text(_bmr_text().replace("polytropic_index = 1.35", ""))
    with pytest.raises(hg.ParameterError, match="missing parameter gas.polytropic_index"):
        hg.load_unit(missing)
    typo = tmp_path / "typo.toml"
    typo.write_text(_bmr_text().replace("[floating_piston]", "[floating_pistn]"))
    with pytest.raises(hg.ParameterError, match="did you mean 'floating_piston.area'"):
        hg.load_unit(typo)
    broken = tmp_path / "broken.toml"
    broken.write_text("[gas\npressure = 1")
    with pytest.raises(hg.ParameterError, match="not a valid TOML file"):
        hg.load_unit(broken)
    with pytest.raises(hg.ParameterError, match="neither a built-in unit"):
        hg.load_unit(tmp_path / "nowhere.toml")
    model = tmp_path / "model.toml"
    model.write_text(_bmr_text().replace('model = "paper"', 'model = "magic"'))
    with pytest.raises(hg.ParameterError, match="unknown model 'magic'"):
        hg.load_unit(model)


@pytest.mark.parametrize(
    "make, says",
    [
        (lambda: hg.Sine(0.0, 0.01), "frequency: must be positive"),
        (lambda: hg.Sine(-2.0, 0.01), "frequency: must be positive"),
        (lambda: hg.Sine(2.0, -0.01), "amplitude: must be zero or positive"),
        (lambda: hg.Sine(float("nan"), 0.01), "finite"),
        (lambda: hg.Sine(2.0, "3 kg"), "not in units of m"),
    ],
)
def test_bad_sines_are_refused(make, says):
    with pytest.raises(hg.ExcitationError, match=says):
        make()


def test_travel_that_would_empty_a_chamber_is_refused_before_any_work(bmr):
    with pytest.raises(hg.ExcitationError, match="would empty the gas volume"):
        hg.simulate(bmr, hg.Sine(1.0, 0.27))
    small_rebound = bmr.with_overrides({"chambers.rebound_volume": "100 cm^3"})
    with pytest.raises(hg.ExcitationError, match="would empty the rebound chamber"):
        hg.simulate(small_rebound, hg.Sine(1.0, 0.05))


def test_bad_run_settings_are_refused(bmr):
    with pytest.raises(hg.ExcitationError, match="cycles"):
        hg.simulate(bmr, hg.Sine(1.0, 0.01), cycles=0)
    with pytest.raises(hg.ExcitationError, match="points_per_cycle"):
        hg.simulate(bmr, hg.Sine(1.0, 0.01), points_per_cycle=2)
    with pytest.raises(hg.ParameterError, match="rtol"):
        hg.SolverSettings(rtol=0)
    with pytest.raises(hg.ParameterError, match=r"method: unknown integrator 'radau'; known: rodas4p, rodas4, rodas3"):
        hg.SolverSettings(method="radau")


def test_a_step_budget_ends_a_run_with_a_solver_error_not_a_nan(bmr):
    # A sine that would overrun is refused before it starts (tests/test_solver_settings.py);
    # a tabulated motion is not estimated, and the core's budget ends it.
    t = np.linspace(0, 2.5, 501)
    table = hg.Tabulated(t, 0.025 * np.sin(2 * np.pi * 2.0 * t))
    with pytest.raises(hg.SolverError, match="step budget") as err:
        hg.simulate(bmr, table, solver=hg.SolverSettings(step_budget=50))
    assert err.value.time > 0 and len(err.value.state) == 4
    assert "state [" not in str(err.value)  # the state is for a program (err.state), not the one-line message
    assert all(np.isfinite(err.value.state))
