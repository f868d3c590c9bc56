"""A measured (tabulated) displacement drives the unit as the rig did."""

import numpy as np
import pytest

import hydrogas as hg


def test_a_tabulated_sine_gives_the_sine_s_loop(bmr):
    t = np.linspace(0, 2.5, 2501)
    table = hg.Tabulated(t, 0.025 * np.sin(2 * np.pi * 2 * t))
    sine = hg.simulate(bmr, hg.Sine(2.0, 0.025))
    tab = hg.simulate(bmr, table, times=sine.time)
    assert np.max(np.abs(tab.force - sine.force)) <= 1e-4 * np.ptp(sine.force)
    np.testing.assert_allclose(tab.velocity, sine.velocity, atol=1e-6)


def test_a_record_that_starts_late_and_off_centre_starts_from_equilibrium(bmr):
    # Held at 20 mm compression from t = 10 s: the force is the static force there, throughout.
    t = 10.0 + np.linspace(0, 0.5, 51)
    res = hg.simulate(bmr, hg.Tabulated(t, np.full_like(t, -0.02)))
    assert res.time[0] == pytest.approx(10.0)
    np.testing.assert_allclose(res.force, bmr.static_force(-0.02), rtol=1e-9)


@pytest.mark.parametrize(
    "time, displacement, says",
    [
        ([0, 1, 2], [0, 0, 0], "at least 4"),
        ([0, 1, 1, 2], [0, 0, 0, 0], "time must increase"),
        ([0, 1, 2, 3], [0, np.nan, 0, 0], "finite"),
        ([0, 1, 2, 3], [0, 0, 0], "one length"),
    ],
)
def test_malformed_tables_are_refused(time, displacement, says):
    with pytest.raises(hg.ExcitationError, match=says):
        hg.Tabulated(time, displacement)


def test_a_table_past_the_stroke_and_samples_outside_it_are_refused(bmr):
    t = np.linspace(0, 1, 101)
    with pytest.raises(hg.ExcitationError, match="would empty the gas volume"):
        hg.simulate(bmr, hg.Tabulated(t, -0.3 * np.sin(np.pi * t)))
    with pytest.raises(hg.ExcitationError, match="within the table"):
        hg.simulate(bmr, hg.Tabulated(t, 0.01 * np.sin(np.pi * t)), times=[0.0, 2.0])
