"""What the designs say: SALib's Sobol indices (first order and total, with
bootstrap intervals) for a sobol design, Morris mu*/sigma for a morris design,
the spread of every measure (any design), and the Pareto front of two measures.

Indices are computed for every numeric measure at every experiment point. A
measure some design could not give (a failed or invalid design) has no Sobol
or Morris index at that point: the row says how many designs were missing.
"""

from __future__ import annotations

import numpy as np

#: Bootstrap resamples and the confidence level of the intervals.
RESAMPLES = 500
CONFIDENCE = 0.95


def _numeric(spec, frame) -> list[str]:
    return [m for m in spec.measures if m in frame.columns and frame[m].dtype.kind in "fi"]


def _per_point(sweep, frame):
    """``(point, its coordinates, its rows in design order)`` for every experiment point."""
    names = [c for c in sweep.spec.experiment.point_names() if c in frame.columns]
    for point, rows in frame.groupby("point", sort=True):
        rows = rows.sort_values("design")
        yield int(point), {c: rows[c].iloc[0] for c in names}, rows


def _usable(rows, measure) -> np.ndarray:
    y = rows[measure].to_numpy(dtype=float).copy()
    if "valid" in rows.columns:
        y[~rows["valid"].to_numpy(dtype=bool)] = np.nan
    return y


def sobol_table(sweep, frame):
    import pandas as pd
    from SALib.analyze import sobol

    spec = sweep.spec
    out = []
    for point, coords, rows in _per_point(sweep, frame):
        for m in _numeric(spec, frame):
            y = _usable(rows, m)
            missing = int(np.isnan(y).sum())
            base = {"measure": m, "point": point, **coords, "missing": missing}
            if missing or len(y) != len(sweep):
                out += [{**base, "factor": f, "S1": np.nan, "S1_conf": np.nan, "ST": np.nan, "ST_conf": np.nan} for f in spec.factor_keys]
                continue
            res = sobol.analyze(sweep.designs.problem, y, calc_second_order=spec.design.second_order,
                                num_resamples=RESAMPLES, conf_level=CONFIDENCE, seed=spec.design.seed)
            for j, f in enumerate(spec.factor_keys):
                out.append({**base, "factor": f, "S1": res["S1"][j], "S1_conf": res["S1_conf"][j],
                            "ST": res["ST"][j], "ST_conf": res["ST_conf"][j]})
    return pd.DataFrame(out)


def morris_table(sweep, frame):
    import pandas as pd
    from SALib.analyze import morris

    spec = sweep.spec
    out = []
    for point, coords, rows in _per_point(sweep, frame):
        for m in _numeric(spec, frame):
            y = _usable(rows, m)
            missing = int(np.isnan(y).sum())
            base = {"measure": m, "point": point, **coords, "missing": missing}
            if missing or len(y) != len(sweep):
                out += [{**base, "factor": f, "mu": np.nan, "mu_star": np.nan, "sigma": np.nan, "mu_star_conf": np.nan} for f in spec.factor_keys]
                continue
            res = morris.analyze(sweep.designs.problem, sweep.designs.unit, y, num_resamples=RESAMPLES,
                                 conf_level=CONFIDENCE, num_levels=spec.design.levels, seed=spec.design.seed)
            for j, f in enumerate(spec.factor_keys):
                out.append({**base, "factor": f, "mu": res["mu"][j], "mu_star": res["mu_star"][j],
                            "sigma": res["sigma"][j], "mu_star_conf": res["mu_star_conf"][j]})
    return pd.DataFrame(out)


def statistics_table(sweep, frame):
    """Spread of every measure at every point over the designs inside the model's validity."""
    import pandas as pd

    out = []
    for point, coords, rows in _per_point(sweep, frame):
        for m in _numeric(sweep.spec, frame):
            y = _usable(rows, m)
            ok = y[~np.isnan(y)]
            row = {"measure": m, "point": point, **coords, "designs": len(y), "used": len(ok)}
            if len(ok):
                q = np.percentile(ok, [5, 50, 95])
                row.update(mean=ok.mean(), std=ok.std(ddof=1) if len(ok) > 1 else np.nan, min=ok.min(),
                           p5=q[0], median=q[1], p95=q[2], max=ok.max())
            out.append(row)
    return pd.DataFrame(out)


def pareto_table(sweep, frame):
    """Every design's two Pareto measures (reduced over the points) and whether it is on the front."""
    import pandas as pd

    p = sweep.spec.pareto
    ok = frame if "valid" not in frame.columns else frame[frame["valid"].astype(bool)]
    reduce = {"max": "max", "min": "min", "mean": "mean"}.get(p.aggregate)
    cols = [p.x, p.y]
    if reduce:
        per = ok.groupby("design")[cols].agg(reduce)
    else:  # absmax
        per = ok.groupby("design")[cols].agg(lambda s: s.iloc[int(np.argmax(np.abs(s.to_numpy())))])
    per = per.dropna()
    sign = np.array([1.0 if s == "min" else -1.0 for s in p.sense])
    v = per.to_numpy() * sign
    front = np.ones(len(v), dtype=bool)
    for i in range(len(v)):
        dominated = np.all(v <= v[i], axis=1) & np.any(v < v[i], axis=1)
        front[i] = not dominated.any()
    values = pd.DataFrame(sweep.designs.values).iloc[per.index.to_numpy()].reset_index(drop=True)
    table = pd.concat([per.reset_index(), values], axis=1)
    table["on_front"] = front
    return table


def analyse(sweep, frame) -> dict:
    """The tables that apply to the sweep's design, by name."""
    tables = {"statistics": statistics_table(sweep, frame)}
    if sweep.spec.design.kind == "sobol":
        tables["sobol"] = sobol_table(sweep, frame)
    if sweep.spec.design.kind == "morris":
        tables["morris"] = morris_table(sweep, frame)
    if sweep.spec.pareto is not None:
        tables["pareto"] = pareto_table(sweep, frame)
    return tables


def write(sweep, frame, folder) -> list:
    from pathlib import Path

    from ..report import write_csv

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, table in analyse(sweep, frame).items():
        path = folder / f"{name}.csv"
        write_csv(table, path)
        written.append(path)
    return written
