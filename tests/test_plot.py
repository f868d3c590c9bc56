"""Plotting in one call: the Axes it returns hold the results' own data, overlaid,
labelled and titled with the unit's overrides."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import hydrogas as hg  # noqa: E402

from hydrogas.plotting import plot_characteristic, plot_loops  # noqa: E402

pytestmark = pytest.mark.usefixtures("close_figures")


@pytest.fixture(scope="module")
def runs(bmr):
    return [hg.simulate(bmr.with_overrides({"gas.pressure": p}), hg.Sine(2.0, 0.025), cycles=2, points_per_cycle=80)
            for p in ("10 MPa", "12 MPa")]


@pytest.mark.parametrize("kind, x, scale", [("loops", "displacement", 1e3), ("force-velocity", "velocity", 1.0), ("time", "time", 1.0)])
def test_res_plot_draws_the_last_cycle_of_the_kind(runs, kind, x, scale):
    res = runs[0]
    ax = res.plot(kind=kind)
    (line,) = ax.get_lines()
    last = res.last_cycle()
    np.testing.assert_allclose(line.get_xdata(), last[x] * scale)
    np.testing.assert_allclose(line.get_ydata(), last["force"] / 1e3)
    assert "(extension +)" in ax.get_xlabel() or kind == "time"
    assert ax.get_ylabel() == "force [kN] (tension +)"
    assert ax.get_title() == "BMR unit (gas.pressure=10 MPa), sine 2 Hz / 25 mm"


def test_plot_onto_a_given_axes_returns_it(runs):
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2)
    assert runs[0].plot(ax=b) is b and not a.get_lines() and len(b.get_lines()) == 1
    plt.close(fig)


def test_overlaid_results_keep_their_labels_and_data(runs):
    ax = hg.plot.loops(runs, labels=["ten", "twelve"])
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["ten", "twelve"]
    for line, res in zip(lines, runs):
        np.testing.assert_allclose(line.get_ydata(), res.last_cycle().force / 1e3)
    # Without labels, what tells them apart: the overrides.
    ax = hg.plot.force_velocity(runs)
    assert [line.get_label() for line in ax.get_lines()] == ["BMR unit (gas.pressure=10 MPa)", "BMR unit (gas.pressure=12 MPa)"]
    assert ax.get_legend() is not None


def test_figure_titles_name_the_overrides(runs):
    titles = [plot_loops(r)._suptitle.get_text() for r in runs]
    assert titles[0] != titles[1]
    assert "gas.pressure=10 MPa" in titles[0] and "gas.pressure=12 MPa" in titles[1] and "2 Hz / 25 mm" in titles[1]
    curve = hg.static_curve(runs[1].unit, np.linspace(-0.03, 0.03, 11))
    assert "gas.pressure=12 MPa" in plot_characteristic(runs[1], curve.displacement, curve.force)._suptitle.get_text()


def test_an_invalid_result_is_drawn_dashed_and_says_so(bmr):
    bad = hg.simulate(bmr, hg.Sine(5.0, 0.05), cycles=2, points_per_cycle=60)
    ok = hg.simulate(bmr, hg.Sine(1.0, 0.01), cycles=2, points_per_cycle=60)
    ax = hg.plot.loops([ok, bad])
    good_line, bad_line = ax.get_lines()
    assert bad_line.get_linestyle() == "--" and bad_line.get_label().endswith("(invalid)")
    assert good_line.get_linestyle() == "-"


def test_wrong_requests_are_one_line_errors(runs):
    with pytest.raises(hg.HydrogasError, match="kind"):
        runs[0].plot(kind="bode")
    with pytest.raises(hg.HydrogasError, match="labels"):
        hg.plot.loops(runs, labels=["one"])
