"""A sweep's figures (PNG): the measures against a point column one curve a
factor value (grids), the main effects of every factor, Sobol indices with their
intervals, Morris mu*/sigma, the spread of every measure, and the Pareto front."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..plotting import _pyplot, save_figure
from . import sensitivity

#: Figures a kind draws at most (of measures, points): a sweep's folder stays readable.
MAX_MEASURES = 6


def _stem(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").lower()


def _valid(frame):
    return frame[frame["valid"].astype(bool)] if "valid" in frame.columns else frame


def _measures(sweep, frame) -> list[str]:
    return [m for m in sweep.spec.measures if m in frame.columns and frame[m].dtype.kind in "fi"][:MAX_MEASURES]


def _fmt(v) -> str:
    return v if isinstance(v, str) else f"{v:.4g}"


def curves(sweep, frame, folder: Path) -> list[Path]:
    """Each measure against ``x`` (by default the point column that varies), one curve
    a value of ``curves`` (by default the first factor) and of any other varying factor."""
    plt = _pyplot()
    spec = sweep.spec
    varying_points = [c for c in spec.experiment.point_names() if c in frame.columns and frame[c].nunique() > 1]
    x = spec.curves.get("x") or (varying_points[0] if varying_points else spec.factor_keys[0])
    by = spec.curves.get("curves") or next((k for k in spec.factor_keys if k != x), None)
    others = [k for k in spec.factor_keys + varying_points if k not in (x, by) and frame[k].nunique() > 1]
    groups = [g for g in [by, *others] if g]
    written = []
    for m in _measures(sweep, frame):
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for label, rows in (frame.groupby(groups, sort=True) if groups else [((), frame)]):
            label = label if isinstance(label, tuple) else (label,)
            rows = rows.sort_values(x)
            ok = rows["valid"].astype(bool).to_numpy() if "valid" in rows.columns else np.ones(len(rows), bool)
            y = rows[m].to_numpy(dtype=float).copy()
            y[~ok] = np.nan
            text = ", ".join(f"{g} = {_fmt(v)}" for g, v in zip(groups, label))
            ax.plot(rows[x], y, marker="o", markersize=3, label=text or None)
        ax.set_xlabel(x)
        ax.set_ylabel(m)
        if x in frame.columns and frame[x].dtype.kind in "fi" and (frame[x] > 0).all() and frame[x].max() / frame[x].min() > 20:
            ax.set_xscale("log")
        ax.grid(True, alpha=0.3)
        if groups:
            ax.legend(fontsize=7, ncol=2)
        ax.set_title(f"{m} against {x}" + (f", one curve a {by}" if by else ""))
        written += save_figure(fig, folder / f"curves_{_stem(m)}.png")
    return written


def main_effects(sweep, frame, folder: Path) -> list[Path]:
    """Each measure against each factor over every design (valid ones), the mean per bin over them."""
    plt = _pyplot()
    ok = _valid(frame)
    keys = sweep.spec.factor_keys
    written = []
    first = ok[ok["point"] == ok["point"].min()] if len(ok) else ok
    for m in _measures(sweep, frame):
        fig, axes = plt.subplots(1, len(keys), figsize=(3.2 * len(keys), 3.2), squeeze=False, sharey=True)
        for ax, k in zip(axes[0], keys):
            xv, yv = first[k], first[m].to_numpy(dtype=float)
            if xv.dtype.kind in "fi":
                ax.plot(xv, yv, ".", alpha=0.4, markersize=3)
                if xv.nunique() > 1:
                    bins = np.unique(np.quantile(xv, np.linspace(0, 1, 11)))
                    idx = np.clip(np.digitize(xv, bins[1:-1]), 0, len(bins) - 2)
                    centres = [xv[idx == b].mean() for b in range(len(bins) - 1) if (idx == b).any()]
                    means = [yv[idx == b].mean() for b in range(len(bins) - 1) if (idx == b).any()]
                    ax.plot(centres, means, "-", color="C3", lw=2)
            else:
                cats = sorted(xv.unique())
                ax.boxplot([yv[(xv == c).to_numpy()] for c in cats], tick_labels=cats)
            ax.set_xlabel(k)
            ax.grid(True, alpha=0.3)
        axes[0][0].set_ylabel(m)
        fig.suptitle(f"Main effects on {m} (point {int(first['point'].min()) if len(first) else 0})")
        fig.tight_layout()
        written += save_figure(fig, folder / f"main_effects_{_stem(m)}.png")
    return written


def sobol_bars(table, folder: Path) -> list[Path]:
    plt = _pyplot()
    written = []
    for (m, point), rows in list(table.groupby(["measure", "point"], sort=False))[: MAX_MEASURES]:
        fig, ax = plt.subplots(figsize=(6, 3.6))
        x = np.arange(len(rows))
        ax.bar(x - 0.2, rows["S1"], 0.4, yerr=rows["S1_conf"], capsize=3, label="first order S1")
        ax.bar(x + 0.2, rows["ST"], 0.4, yerr=rows["ST_conf"], capsize=3, label="total ST")
        ax.set_xticks(x, rows["factor"], rotation=20, fontsize=8)
        ax.set_ylabel("Sobol index")
        ax.set_title(f"Sobol indices of {m} (point {point}), 95 % bootstrap intervals", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(True, axis="y", alpha=0.3)
        fig.tight_layout()
        written += save_figure(fig, folder / f"sobol_{_stem(m)}_p{point}.png")
    return written


def morris_scatter(table, folder: Path) -> list[Path]:
    plt = _pyplot()
    written = []
    for (m, point), rows in list(table.groupby(["measure", "point"], sort=False))[: MAX_MEASURES]:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.errorbar(rows["mu_star"], rows["sigma"], xerr=rows["mu_star_conf"], fmt="o", capsize=3)
        for _, r in rows.iterrows():
            ax.annotate(r["factor"], (r["mu_star"], r["sigma"]), fontsize=8, xytext=(4, 4), textcoords="offset points")
        ax.set_xlabel("mu* (mean |elementary effect|, per unit of the factor's range)")
        ax.set_ylabel("sigma")
        ax.set_title(f"Morris screening of {m} (point {point})", fontsize=9)
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        written += save_figure(fig, folder / f"morris_{_stem(m)}_p{point}.png")
    return written


def spread(sweep, frame, folder: Path) -> list[Path]:
    """Histograms of every measure at the first point over the valid designs."""
    plt = _pyplot()
    ok = _valid(frame)
    written = []
    if not len(ok):
        return written
    first = ok[ok["point"] == ok["point"].min()]
    for m in _measures(sweep, frame):
        y = first[m].to_numpy(dtype=float)
        y = y[np.isfinite(y)]
        if not len(y):
            continue
        fig, ax = plt.subplots(figsize=(5.5, 3.6))
        ax.hist(y, bins=min(40, max(5, len(y) // 10)))
        lo, hi = np.percentile(y, [5, 95])
        for v in (lo, hi):
            ax.axvline(v, color="C3", ls="--")
        ax.set_xlabel(m)
        ax.set_ylabel("designs")
        ax.set_title(f"Spread of {m}: 5-95 % from {lo:.4g} to {hi:.4g} ({len(y)} designs)", fontsize=9)
        fig.tight_layout()
        written += save_figure(fig, folder / f"spread_{_stem(m)}.png")
    return written


def pareto(sweep, table, folder: Path) -> list[Path]:
    plt = _pyplot()
    p = sweep.spec.pareto
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(table[p.x], table[p.y], ".", color="0.6", label="designs")
    front = table[table["on_front"]].sort_values(p.x)
    ax.plot(front[p.x], front[p.y], "o-", color="C3", label="Pareto front")
    if len(front) <= 12:
        for _, r in front.iterrows():
            text = ", ".join(_fmt(r[k]) for k in sweep.spec.factor_keys)
            ax.annotate(text, (r[p.x], r[p.y]), fontsize=7, xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel(f"{p.x} ({p.aggregate} over the points, {p.sense[0]}imised)")
    ax.set_ylabel(f"{p.y} ({p.aggregate} over the points, {p.sense[1]}imised)")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, folder / "pareto.png")


def write_all(sweep, frame, folder: "str | Path") -> list[Path]:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if not len(frame):
        return []
    kind = sweep.spec.design.kind
    written = main_effects(sweep, frame, folder)
    if kind == "grid":
        written += curves(sweep, frame, folder)
    else:
        written += spread(sweep, frame, folder)
    tables = sensitivity.analyse(sweep, frame)
    if "sobol" in tables:
        written += sobol_bars(tables["sobol"], folder)
    if "morris" in tables:
        written += morris_scatter(tables["morris"], folder)
    if "pareto" in tables:
        written += pareto(sweep, tables["pareto"], folder)
    return written
