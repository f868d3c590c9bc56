"""One sign convention in every figure: the rig's (MTS), extension and tension
positive (docs/physics.md section 2), read back from the plotted line data."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import hydrogas as hg  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")
from hydrogas import gas_spring  # noqa: E402
from hydrogas.plotting import plot_characteristic, plot_damping_family, plot_loops, plot_peak_damping, plot_static  # noqa: E402
from hydrogas.testplan import linear_spring  # noqa: E402


@pytest.fixture(scope="module")
def curve(bmr):
    return hg.static_curve(bmr, np.linspace(-0.04, 0.04, 41))


def test_the_static_curve_is_drawn_extension_and_tension_positive(curve):
    fig = plot_static(curve, *linear_spring(curve))
    ax_f = fig.axes[0]
    line = ax_f.get_lines()[0]
    x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    np.testing.assert_allclose(x, curve.displacement * 1e3)
    np.testing.assert_allclose(y, curve.force / 1e3)
    # Independent of the code's signs: the unit carries its load in compression, so
    # the force is negative; extension lets the gas expand, its pressure and the
    # compressive force fall, so the plotted force rises to the right.
    assert np.all(y < 0)
    assert np.all(np.diff(y) / np.diff(x) > 0)
    assert "(extension +)" in ax_f.get_xlabel() and "(tension +)" in ax_f.get_ylabel()
    # The energy stored above the static load grows towards compression (the left), more for the gas spring.
    energy = fig.axes[1].get_lines()[0]
    e_x, e_y = np.asarray(energy.get_xdata()), np.asarray(energy.get_ydata())
    assert e_y[np.argmin(e_x)] > e_y[np.argmin(np.abs(e_x))]


def test_the_gas_spring_figure_is_drawn_extension_and_tension_positive(bmr):
    table = gas_spring.response(bmr, [0.1, 1.0], "1.5 s")
    loops, _ = gas_spring.plot_gas_spring(bmr, "1.5 s", "25 mm", table)
    ax = loops.axes[0]
    iso = ax.get_lines()[0]
    x, y = np.asarray(iso.get_xdata()), np.asarray(iso.get_ydata())
    assert x.min() == pytest.approx(-25.0, rel=1e-3) and x.max() == pytest.approx(25.0, rel=1e-3)
    assert np.all(y < 0)  # the gas pushes the rod out: a compressive (negative) force on the rod
    # Boyle: at -25 mm the gas is smaller and the force larger in magnitude than at +25 mm.
    assert y[np.argmin(x)] < y[np.argmax(x)]
    assert "(extension +)" in ax.get_xlabel() and "(tension +)" in ax.get_ylabel()
    changed = bmr.with_overrides({"gas.pressure": "12 MPa"})
    loops, stiffness = gas_spring.plot_gas_spring(changed, "1.5 s", "25 mm", table)
    assert "BMR unit (gas.pressure=12 MPa)" in loops.axes[0].get_title()
    assert stiffness._suptitle.get_text() == "BMR unit (gas.pressure=12 MPa)"


def _figures(bmr, curve):
    runs = [hg.simulate(bmr, hg.Sine(2.0, a), cycles=2, points_per_cycle=60) for a in (0.01, 0.02)]
    plan = hg.run_test_plan(bmr, hg.TestPlan([2.0], [0.01, 0.02], cycles=2, points_per_cycle=60))
    table = gas_spring.response(bmr, [1.0], "1.5 s")
    return [plot_loops(runs[0]), plot_damping_family(runs, 2.0), plot_peak_damping(plan.summary, [2.0]),
            plot_characteristic(runs[1], curve.displacement, curve.force), plot_static(curve, *linear_spring(curve)),
            *gas_spring.plot_gas_spring(bmr, "1.5 s", "25 mm", table)]


def test_every_figure_labels_the_one_convention(bmr, curve):
    for fig in _figures(bmr, curve):
        for ax in fig.axes:
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                assert "compression +" not in label and "travel" not in label, label
                if label.startswith(("displacement", "velocity", "peak velocity")):
                    assert "extension +" in label or "rebound +" in label, label
                if "force" in label:
                    assert "tension +" in label or "rebound +" in label, label
