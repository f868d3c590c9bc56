"""Figures, drawn the way the paper draws them: force in kN, travel in mm,
extension and tension positive (the MTS convention, docs/physics.md section 2)
in every figure. Points outside the model's validity are drawn dashed and grey
and say so in the legend. The panels are `hydrogas.plot`'s one-call plots;
titles name the unit with its overrides.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .files import write_atomic
from .plot import INVALID_STYLE, _pyplot, draw, motion_label, unit_label
from .simulation import SimulationResult

__all__ = ["INVALID_STYLE", "plot_characteristic", "plot_damping_family", "plot_loops", "plot_peak_damping", "plot_static",
           "save_figure"]


def save_figure(fig, path: "str | Path", formats: tuple[str, ...] | None = None) -> list[Path]:
    """Saves ``fig`` at ``path`` (or, with ``formats``, at ``path`` with each
    suffix), each file whole or not at all; closes the figure."""
    path = Path(path)
    targets = [path] if formats is None else [path.with_suffix("." + f) for f in formats]
    for target in targets:
        write_atomic(target, lambda tmp: fig.savefig(tmp, dpi=110))
    _pyplot().close(fig)
    return targets


def _label(result: SimulationResult) -> str:
    return f"{result.experiment.amplitude * 1e3:g} mm"


def plot_loops(result: SimulationResult, path: "str | Path | None" = None):
    """Force against time, displacement and velocity (the paper's Figs. 5-7)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    for ax, kind, title in zip(axes, ("time", "loops", "force-velocity"),
                               ("Force against time", "Force against displacement", "Force against velocity")):
        draw([result], kind, ax=ax, labels=[""])
        ax.set_title(title)
    note = "" if result.valid else " - outside the model's validity"
    fig.suptitle(f"{result.label()}{note}")
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_damping_family(results: list[SimulationResult], frequency: float, what: str | None = None):
    """Damping force against displacement and against velocity at one frequency,
    the amplitudes as a family (the paper's Figs. 10-15); ``what`` names the
    point (default "f Hz"; a road plan gives its speed and wavelength)."""
    plt = _pyplot()
    fig, (ax_s, ax_v) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    colors = plt.cm.viridis(np.linspace(0, 0.9, max(len(results), 2)))
    labels = [_label(r) for r in results]
    for result, color, label in zip(results, colors, labels):
        for ax, kind in ((ax_s, "loops"), (ax_v, "force-velocity")):
            draw([result], kind, ax=ax, labels=[label], y="damping_force", color=color, lw=1.3)
    what = what or f"{frequency:g} Hz"
    ax_s.set_title(f"Damping force against displacement, {what}", fontsize=10)
    ax_v.set_title(f"Damping force against velocity, {what}", fontsize=10)
    for ax in (ax_s, ax_v):
        ax.axhline(0, color="k", lw=0.5)
    ax_v.legend(title="amplitude", fontsize=8)
    if results:
        fig.suptitle(unit_label(results[0]))
    return fig


def plot_peak_damping(summary, frequencies=None, *, groups=None, title: str | None = None):
    """Peak damping force against peak velocity in rebound and compression, one
    curve a frequency (the paper's Figs. 16-18); invalid points hollow, dashed.

    ``groups`` (``[(label, row indices), ...]``) draws one curve a group instead:
    a road plan's roads, two of one frequency apart. ``title`` names the unit."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    if groups is None:
        frequencies = list(dict.fromkeys(summary["frequency"] if frequencies is None else frequencies))
        groups = [(f"{f:g} Hz", list(summary.index[summary["frequency"] == f])) for f in frequencies]
    colors = plt.cm.plasma(np.linspace(0, 0.85, max(len(groups), 2)))
    for (label, indices), color in zip(groups, colors):
        rows = summary.loc[indices].sort_values("amplitude")
        v = np.concatenate([rows["peak_velocity_compression"].to_numpy()[::-1], rows["peak_velocity_rebound"].to_numpy()])
        d = np.concatenate([rows["peak_damping_force_compression"].to_numpy()[::-1], rows["peak_damping_force_rebound"].to_numpy()]) / 1e3
        ok = np.concatenate([rows["valid"].to_numpy()[::-1], rows["valid"].to_numpy()]).astype(bool)
        ax.plot(v, d, color=color, lw=0.8, **({"linestyle": "--"} if not ok.all() else {}))
        ax.plot(v[ok], d[ok], "o", color=color, label=label)
        if (~ok).any():
            ax.plot(v[~ok], d[~ok], "o", mfc="none", color=color, label=f"{label} (invalid)")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("peak velocity [m/s] (rebound +, compression -)")
    ax.set_ylabel("peak damping force [kN] (rebound +)")
    ax.set_title("Peak damping force against peak velocity" + (f", {title}" if title else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return fig


def plot_characteristic(result: SimulationResult, static_displacement, static_force):
    """The unit's characteristic at one point (the paper's Fig. 19): the force
    loop over the gas-spring curve, and the force against velocity."""
    plt = _pyplot()
    fig, (ax_s, ax_v) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    draw([result], "loops", ax=ax_s, labels=["force loop"])
    ax_s.plot(np.asarray(static_displacement) * 1e3, np.asarray(static_force) / 1e3, "k--", lw=1, label="static (gas spring)")
    draw([result], "force-velocity", ax=ax_v, labels=[""])
    for ax in (ax_s, ax_v):
        ax.set_title("")
    ax_s.legend(fontsize=8)
    note = "" if result.valid else " (outside the model's validity)"
    fig.suptitle(f"Characteristic of the {unit_label(result)} at {motion_label(result)}{note}")
    return fig


def plot_static(curve, linear_force, linear_energy):
    """The gas spring's static force-deflection curve beside a linear spring (a
    torsion bar) of the same static load and mid-stroke rate, and the energy
    each stores (the paper's Figs. 1-2), in the MTS convention of every figure:
    displacement extension positive, force tension positive (the static load is
    a negative force, growing in magnitude towards compression, on the left)."""
    plt = _pyplot()
    fig, (ax_f, ax_e) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    s_mm = curve.displacement * 1e3
    ax_f.plot(s_mm, curve.force / 1e3, lw=1.6, label="hydro-gas unit (static)")
    ax_f.plot(s_mm, np.asarray(linear_force) / 1e3, "--", lw=1.2, label="linear spring, same load and rate")
    ax_f.set_ylabel("static force [kN] (tension +)")
    ax_f.set_title("Static force against displacement")
    # The static load's own work (F_0 Z) is the same for both springs: show what each stores above it.
    f0 = -curve.force[int(np.argmin(np.abs(curve.displacement)))]
    preload = f0 * (-curve.displacement)
    gas_e, lin_e = (curve.energy - preload) / 1e3, (np.asarray(linear_energy) - preload) / 1e3
    ax_e.plot(s_mm, gas_e, lw=1.6, label="hydro-gas unit")
    ax_e.plot(s_mm, lin_e, "--", lw=1.2, label="linear spring")
    i = int(np.argmin(s_mm))  # the deepest compression
    ax_e.annotate(f"{gas_e[i]:.3f} kJ", (s_mm[i], gas_e[i]), textcoords="offset points", xytext=(8, 4), fontsize=8)
    ax_e.annotate(f"{lin_e[i]:.3f} kJ", (s_mm[i], lin_e[i]), textcoords="offset points", xytext=(8, -14), fontsize=8)
    ax_e.set_ylabel("energy stored above the static load [kJ]")
    ax_e.set_title("Energy stored to a displacement")
    for ax in (ax_f, ax_e):
        ax.set_xlabel("displacement [mm] (extension +)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return fig
