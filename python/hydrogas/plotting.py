"""Figures, drawn the way the paper draws them (force in kN, travel in mm)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .simulation import SimulationResult


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: "str | Path") -> None:
    """Saves ``fig`` whole or not at all (written aside, then renamed)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent if str(path.parent) else ".")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def plot_loops(result: SimulationResult, path: "str | Path | None" = None):
    """Force against time, displacement and velocity (the paper's Figs. 5-7) of ``result``."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    kn = result.force / 1e3
    panels = [
        (result.time, "time [s]", "Force against time"),
        (result.displacement * 1e3, "displacement [mm] (extension +)", "Force against displacement"),
        (result.velocity, "velocity [m/s] (extension +)", "Force against velocity"),
    ]
    for ax, (x, label, title) in zip(axes, panels):
        ax.plot(x, kn, lw=1.4)
        ax.set_xlabel(label)
        ax.set_ylabel("force [kN] (tension +)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{result.unit_name} unit, sine {result.experiment.label()}")
    if path is not None:
        save_figure(fig, path)
        plt.close(fig)
    return fig
