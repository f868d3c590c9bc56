"""Plotting in one call, onto an Axes: one result or several overlaid.

>>> import hydrogas as hg
>>> unit = hg.load_unit("bmr")
>>> runs = [hg.simulate(unit.with_overrides({"gas.pressure": p}), hg.Sine(2.0, 0.025), cycles=2) for p in ("10 MPa", "12 MPa")]
>>> ax = hg.plot.loops(runs, labels=["10 MPa", "12 MPa"])
>>> [line.get_label() for line in ax.get_lines()]
['10 MPa', '12 MPa']

Every figure uses the rig's (MTS) convention of docs/physics.md section 2:
displacement and velocity positive in extension, force positive in tension;
force in kN, travel in mm. A sine shows its last cycle (the steady one);
other motions their whole run. Results outside the model's validity are drawn
dashed and grey, "(invalid)" in the legend. The figure functions of
`hydrogas.plotting` (the report's figures) draw their panels with these.
"""

from __future__ import annotations

import os
import sys
from typing import Sequence

#: How a result outside the model's validity is drawn.
INVALID_STYLE = {"color": "0.6", "linestyle": "--"}

#: kind -> (trace on the x axis, its scale to the axis unit, axis label).
KINDS = {
    "loops": ("displacement", 1e3, "displacement [mm] (extension +)"),
    "force-velocity": ("velocity", 1.0, "velocity [m/s] (extension +)"),
    "time": ("time", 1.0, "time [s]"),
}
#: The quantities on the y axis: trace -> (scale, axis label).
Y_AXES = {
    "force": (1e-3, "force [kN] (tension +)"),
    "damping_force": (1e-3, "damping force [kN] (rebound +)"),
    "p1": (1e-6, "rebound-chamber pressure [MPa]"),
    "p2": (1e-6, "compression-chamber pressure [MPa]"),
    "p_gas": (1e-6, "gas pressure [MPa]"),
}


def _pyplot():
    """pyplot, on the Agg backend where no backend was chosen (a command, a
    script without a display); a notebook's or the user's backend is kept."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _shown(result):
    from .experiment import Sine

    return result.last_cycle() if isinstance(result.experiment, Sine) and result.cycles > 1 else result


def _as_list(results) -> list:
    from .simulation import SimulationResult

    return [results] if isinstance(results, SimulationResult) else list(results)


def unit_label(result) -> str:
    """``"BMR unit (gas.pressure=12 MPa)"``: the result's unit with its overrides."""
    return result.unit.label() if result.unit is not None else f"{result.unit_name} unit"


def motion_label(result) -> str:
    """``"sine 2 Hz / 25 mm"``."""
    from .experiment import Sine

    return ("sine " if isinstance(result.experiment, Sine) else "") + result.experiment.label()


def default_labels(results: Sequence) -> list[str]:
    """What tells the results apart: their unit with its overrides, or their motion, or both."""
    units = [unit_label(r) for r in results]
    motions = [motion_label(r) for r in results]
    by_unit, by_motion = len(set(units)) > 1, len(set(motions)) > 1
    if by_unit and not by_motion:
        return units
    if by_motion and not by_unit:
        return motions
    return [f"{u}, {m}" for u, m in zip(units, motions)]


def draw(results, kind: str = "loops", ax=None, labels: Sequence[str] | None = None, y: str = "force", **style):
    """Draws ``y`` (default the force) against the ``kind``'s x axis for every
    result on ``ax`` (a new figure when None); returns the Axes.

    ``kind``: "loops" (against displacement), "force-velocity" (against
    velocity) or "time". ``labels`` name the lines in the legend (default:
    what differs between the results); ``style`` goes to ``Axes.plot``.
    """
    from .errors import HydrogasError

    if kind not in KINDS:
        raise HydrogasError(f"kind: {kind!r} is not one of {', '.join(KINDS)}")
    if y not in Y_AXES:
        raise HydrogasError(f"y: {y!r} is not one of {', '.join(Y_AXES)}")
    results = _as_list(results)
    if not results:
        raise HydrogasError("nothing to plot: the list of results is empty")
    if labels is not None and len(labels) != len(results):
        raise HydrogasError(f"labels: {len(labels)} for {len(results)} results")
    if ax is None:
        _, ax = _pyplot().subplots(figsize=(7, 5), constrained_layout=True)
    x_name, x_scale, x_label = KINDS[kind]
    y_scale, y_label = Y_AXES[y]
    names = list(labels) if labels is not None else default_labels(results)
    for result, name in zip(results, names):
        shown = _shown(result)
        line_style = {"lw": 1.4, **style}
        if not result.valid:
            line_style.update(INVALID_STYLE)
            name = f"{name} (invalid)" if name else "(invalid)"
        ax.plot(shown[x_name] * x_scale, shown[y] * y_scale, label=name or None, **line_style)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(alpha=0.3)
    if len(results) == 1:
        ax.set_title(results[0].label() + ("" if results[0].valid else " (outside the model's validity)"), fontsize=9)
    elif any(names):
        ax.legend(fontsize=8)
    return ax


def loops(results, labels: Sequence[str] | None = None, ax=None, **style):
    """Force against displacement (the loops of the paper's Fig. 6), overlaid; returns the Axes."""
    return draw(results, "loops", ax=ax, labels=labels, **style)


def force_velocity(results, labels: Sequence[str] | None = None, ax=None, **style):
    """Force against velocity (the paper's Fig. 7), overlaid; returns the Axes."""
    return draw(results, "force-velocity", ax=ax, labels=labels, **style)


def force_time(results, labels: Sequence[str] | None = None, ax=None, **style):
    """Force against time (the paper's Fig. 5), overlaid; returns the Axes."""
    return draw(results, "time", ax=ax, labels=labels, **style)


__all__ = ["INVALID_STYLE", "KINDS", "Y_AXES", "default_labels", "draw", "force_time", "force_velocity", "loops", "motion_label", "unit_label"]
