"""Writing a ride's and a ride-limit's results: series (Parquet), tables (CSV), figures
(PNG and SVG) and one self-contained report.html (the test plan's embedding, shared)."""

from __future__ import annotations

import datetime as _dt
import html
import math
from pathlib import Path
from typing import Callable

import pandas as pd

from .. import __version__
from ..files import together, write_text_atomic
from ..report import figures_html, html_page, save_embedded, write_csv
from . import plots
from .result import RideResult

#: summary.csv columns the ride report shows: (column, heading, scale, format).
_SHOWN = [
    ("seat_weighted_rms", "a_w seat [m/s^2]", 1, "{:.3g}"),
    ("seat_mtvv", "MTVV [m/s^2]", 1, "{:.3g}"),
    ("seat_crest_factor", "crest factor", 1, "{:.3g}"),
    ("seat_vdv", "VDV [m/s^1.75]", 1, "{:.3g}"),
    ("pitch_weighted_rms", "a_w pitch [rad/s^2]", 1, "{:.3g}"),
    ("absorbed_power", "absorbed power [W]", 1, "{:.3g}"),
    ("dynamic_tyre_load_max", "dyn. tyre load (max)", 1, "{:.3g}"),
    ("lift_off_share_max", "lift-off share (max)", 1, "{:.3g}"),
    ("wheel_travel_rms_max", "travel r.m.s. [mm]", 1e3, "{:.3g}"),
    ("wheel_travel_max", "travel max [mm]", 1e3, "{:.3g}"),
    ("wheel_travel_min", "travel min [mm]", 1e3, "{:.3g}"),
    ("stop_contacts", "stop contacts", 1, "{:.0f}"),
    ("unit_power_max", "unit heat (max) [W]", 1, "{:.4g}"),
]


def ride_figures(result: RideResult, bar: RideResult | None = None):
    """(file stem, title, caption, factory) of every figure of a ride's report."""
    return [
        ("seat_acceleration", "Seat acceleration", "Vertical acceleration at the driver's seat against time, raw and "
         "W_k-weighted, and its PSD (Welch) with the ISO 2631-1 W_k weighting drawn over it (docs/vehicle.md section 6.1).",
         lambda: plots.plot_seat(result)),
        ("histograms", "Wheel travel and tyre force", "Every station's wheel travel (working space) and tyre force "
         "(road holding; 0 is a wheel off the ground).", lambda: plots.plot_histograms(result)),
        ("unit_loops", "Unit force against travel", "Each unit's force against its displacement over the run.",
         lambda: plots.plot_unit_loops(result)),
        ("fig1_wheel_force", "Wheel force against wheel travel", "Station 1's static wheel force (unit force times "
         "motion ratio) against wheel travel, beside a torsion bar of the same static load and rate: the paper's Fig. 1 "
         "through the arm (docs/vehicle.md section 3.3); the run's loop over it.", lambda: plots.plot_fig1(result, 0, bar)),
    ]


def _summary_table(frames: list[pd.DataFrame]) -> str:
    e = html.escape
    head = "<th>suspension</th>" + "".join(f"<th>{e(h)}</th>" for _, h, _, _ in _SHOWN) + "<th>comfort</th><th>valid</th>"
    rows = []
    for frame in frames:
        row = frame.iloc[0]
        cells = f"<td>{e(str(row['suspension']))}</td>"
        for key, _, scale, fmt in _SHOWN:
            value = row.get(key, math.nan)
            cells += f"<td class=n>{fmt.format(value * scale) if pd.notna(value) else '-'}</td>"
        cells += f"<td>{e(str(row['comfort']))}</td>"
        cells += "<td>yes</td>" if row["valid"] else f"<td>no: {e(str(row['invalid_reason']))}</td>"
        rows.append(f"<tr class={'ok' if row['valid'] else 'bad'}>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _stations_table(result: RideResult) -> str:
    e = html.escape
    head = ("<th>station</th><th>x [m]</th><th>static tyre force [kN]</th><th>dyn. tyre load</th><th>lift-off share</th>"
            "<th>travel r.m.s. [mm]</th><th>travel max / min [mm]</th><th>stop contacts</th><th>stop peak [kN]</th><th>unit heat [W]</th>")
    rows = []
    for i, (st, m) in enumerate(zip(result.vehicle.spec["stations"], result.measures["stations"])):
        rows.append(
            f"<tr><td>{e(st['name'])}</td><td class=n>{st['x']:.3g}</td><td class=n>{result.static_tyre_forces[i] / 1e3:.4g}</td>"
            f"<td class=n>{m['dynamic_tyre_load']:.3g}</td><td class=n>{m['lift_off_share']:.3g}</td>"
            f"<td class=n>{m['wheel_travel_rms'] * 1e3:.3g}</td><td class=n>{m['wheel_travel_max'] * 1e3:.3g} / {m['wheel_travel_min'] * 1e3:.3g}</td>"
            f"<td class=n>{m.get('stop_contacts', 0)}</td><td class=n>{m.get('stop_peak_force', 0.0) / 1e3:.3g}</td>"
            f"<td class=n>{m.get('unit_power', math.nan):.4g}</td></tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def figure_columns(n_stations: int) -> list[str]:
    """The series `ride_figures` draws from (the seat's, and each station's travel, tyre force
    and unit force against its stroke and motion ratio)."""
    return ["time", "seat_acc"] + [f"{c}_{i}" for i in range(n_stations)
                                   for c in ("wheel_travel", "tyre_force", "unit_s", "unit_force", "motion_ratio")]


def write_ride(result: RideResult, directory: "str | Path", bar: RideResult | None = None,
               progress: Callable[[str], None] | None = None, series=None) -> list[Path]:
    """Writes series.parquet, summary.csv, the figures and report.html into ``directory``
    (with ``bar``, the torsion-bar twin's run: its series and its summary row too), all of
    them or, on a failure, none; ``series`` the series the Parquet files keep (every one the
    run holds by default)."""
    out = Path(directory)
    with together():
        written = [result.to_parquet(out / "series.parquet", columns=series)]
        frames = [result.summary]
        if bar is not None:
            written.append(bar.to_parquet(out / "series_torsion_bar.parquet", columns=series))
            frames.append(bar.summary)
        table = pd.concat(frames, ignore_index=True)
        # The run's record; the twin's row differs from it only in its suspension.
        table.attrs = {**frames[0].attrs, **({"rows": "the vehicle on its units, then its torsion-bar twin"} if bar is not None else {})}
        write_csv(table, out / "summary.csv")
        written.append(out / "summary.csv")
        embedded = []
        for stem, title, caption, make in ride_figures(result, bar):
            if progress:
                progress(stem)
            paths, item = save_embedded(make(), out, stem, title, caption)
            written += paths
            embedded.append(item)
        write_text_atomic(out / "report.html", _ride_html(result, frames, embedded, bar))
    written.append(out / "report.html")
    return written


def _validity(results) -> str:
    bad = [r for r in results if not r.valid]
    if not bad:
        return "<p>The run stayed inside the unit models' validity (all absolute pressures above zero, all volumes positive).</p>"
    return "".join(f"<p class=warn>{html.escape(r.vehicle.suspension)}: {html.escape(r.invalid_reason)}; its measures are "
                   "marked invalid (docs/physics.md section 6).</p>" for r in bad)


def _ride_html(result: RideResult, frames, figures, bar=None) -> str:
    e = html.escape
    v = result.vehicle
    when = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    m = result.measures
    body = f"""<h1>Ride of {e(v.name)} on {e(result.road.label())}</h1>
<p>{e(v.description.rstrip('.') + '.' if v.description else '')} {v.n_stations} station{'s' if v.n_stations > 1 else ''}, suspension
<code>{e(v.suspension)}</code>; {result.speed * 3.6:.4g} km/h over {result.distance:.4g} m ({result.data['time'][-1]:.4g} s),
sampled at {result.sample_rate:g} Hz from the static equilibrium. Comfort at the driver's seat by ISO 2631-1: <b>{e(m['comfort'])}</b>
(a_w = {m['seat_weighted_rms']:.3g} m/s^2); absorbed power {m['absorbed_power']:.3g} W against the {m['absorbed_power_limit']:g} W limit.
Made by hydrogas {e(__version__)} on {when}.</p>
<h2>Validity</h2>
{_validity([result] + ([bar] if bar is not None else []))}
<h2>Measures</h2>
{_summary_table(frames)}
<p>a_w: W_k-weighted r.m.s. of the vertical seat acceleration; MTVV: its largest 1 s running r.m.s.; VDV: the fourth-power dose;
pitch: W_e-weighted r.m.s. of the hull's pitch acceleration; dyn. tyre load: r.m.s. of the tyre force's change over its static value;
unit heat: mean power dissipated in the unit (docs/vehicle.md section 6). All columns, in SI, are in <code>summary.csv</code>;
every series in <code>series.parquet</code>.</p>
<h2>Stations</h2>
{_stations_table(result)}
<h2>Figures</h2>
{figures_html(figures)}
"""
    return html_page(f"hydrogas ride: {v.name}", body)


def write_ride_limit(limit, directory: "str | Path", progress: Callable[[str], None] | None = None) -> list[Path]:
    """Writes ride_limit.csv (every class and speed), limit_speeds.csv, the figure and report.html,
    all of them or, on a failure, none."""
    with together():
        return _write_ride_limit(limit, Path(directory), progress)


def _write_ride_limit(limit, out: Path, progress: Callable[[str], None] | None) -> list[Path]:
    write_csv(limit.table, out / "ride_limit.csv")
    write_csv(limit.limits, out / "limit_speeds.csv")
    written = [out / "ride_limit.csv", out / "limit_speeds.csv"]
    if progress:
        progress("figure")
    paths, item = save_embedded(plots.plot_ride_limit(limit), out, "ride_limit", "Absorbed power against speed",
                                f"Absorbed power at the driver's seat (docs/vehicle.md section 6.3) and the W_k-weighted r.m.s. against speed on each "
                                f"ISO 8608 class; the triangles mark where the absorbed power reaches {limit.limit_w:g} W: the ride-limited speed.")
    written += paths
    e = html.escape
    rows = "".join(
        f"<tr><td>{e(r['road_class'])}</td><td class=n>{r['gd0'] * 1e6:g}</td><td class=n>"
        f"{'-' if not math.isfinite(r['limit_speed']) else format(r['limit_speed'] * 3.6, '.3g')}</td><td>{e(r['note'])}</td></tr>"
        for _, r in limit.limits.iterrows())
    bad = limit.table[~limit.table["valid"].astype(bool)]
    notes = "" if bad.empty else "<p class=warn>" + "; ".join(
        f"class {e(r['road_class'])} at {r['speed'] * 3.6:.3g} km/h: {e(str(r['invalid_reason']))}" for _, r in bad.iterrows()) + "</p>"
    body = f"""<h1>Ride-limited speed of {e(limit.vehicle.name)} ({e(limit.vehicle.suspension)})</h1>
<p>Absorbed power at the driver's seat against speed on ISO 8608 roads; the ride-limited speed is where it reaches
{limit.limit_w:g} W (interpolated linearly between the speeds run). Made by hydrogas {e(__version__)}.</p>
<table><thead><tr><th>class</th><th>G_d(n0) [1e-6 m^3]</th><th>ride-limited speed [km/h]</th><th>note</th></tr></thead><tbody>{rows}</tbody></table>
{notes}
{figures_html([item])}
<p>Every class and speed in <code>ride_limit.csv</code>; the limits in <code>limit_speeds.csv</code> (SI: speeds in m/s,
absorbed power in W, weighted r.m.s. in m/s^2, G_d(n0) in m^3).</p>
"""
    write_text_atomic(out / "report.html", html_page(f"hydrogas ride-limit: {limit.vehicle.name}", body))
    written.append(out / "report.html")
    return written


__all__ = ["ride_figures", "write_ride", "write_ride_limit"]
