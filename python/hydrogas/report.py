"""Writing a test plan's results: the summary and cycles tables, the paper's
figures (PNG and SVG) and one self-contained HTML report that opens offline."""

from __future__ import annotations

import base64
import datetime as _dt
import html
from pathlib import Path
from typing import Callable


from . import __version__, tables
from .files import csv_safe, plan_folder, staged, together, write_text_atomic
from .parameters import parameter_table
from .plotting import plot_characteristic, plot_damping_family, plot_loops, plot_peak_damping, plot_static, save_figure
from .testplan import PlanResult, linear_spring

FIGURE_FORMATS = ("png", "svg")

#: summary.csv columns shown in the report, with their display unit and scale.
_SHOWN = [
    ("frequency", "f [Hz]", 1, "{:.3g}"),
    ("amplitude", "A [mm]", 1e3, "{:.3g}"),
    ("peak_velocity_rebound", "v reb [m/s]", 1, "{:.3f}"),
    ("peak_velocity_compression", "v comp [m/s]", 1, "{:.3f}"),
    ("peak_damping_force_rebound", "Fd reb [kN]", 1e-3, "{:.3f}"),
    ("peak_damping_force_compression", "Fd comp [kN]", 1e-3, "{:.3f}"),
    ("peak_force_rebound", "F max [kN]", 1e-3, "{:.2f}"),
    ("peak_force_compression", "F min [kN]", 1e-3, "{:.2f}"),
    ("energy_per_cycle", "E/cycle [J]", 1, "{:.1f}"),
    ("equivalent_damping", "c eq [kN s/m]", 1e-3, "{:.2f}"),
    ("dynamic_stiffness", "|K*| [kN/m]", 1e-3, "{:.0f}"),
]


def write_csv(frame, path: Path) -> None:
    """``frame`` as CSV, whole or not at all; a frame with ``attrs`` (a plan's
    summary and cycles, a result's traces) gets them as the ``# key: value``
    header of `hydrogas.tables` (``pandas.read_csv(path, comment="#")``)."""
    if frame.attrs:
        tables.write_csv(frame, path)
    else:
        write_text_atomic(path, tables._quoting_hashes(csv_safe(frame), lambda d: d.to_csv(index=False, float_format="%.10g")))


def _figures(result: PlanResult):
    """(file stem, title, caption, figure factory) for every figure of the report,
    drawn only from the plan's own points: the loops and the characteristic at
    the points nearest the paper's 2 Hz / 25 mm and 2 Hz / 30 mm, one damping
    figure a distinct frequency (a road plan: a distinct road)."""
    summary = result.summary
    i_head = result.nearest_point(2.0, 0.025)
    i_char = result.nearest_point(2.0, 0.030)
    headline, character = result.results[i_head], result.results[i_char]
    lin_force, lin_energy = linear_spring(result.static)
    # A point whose solve failed has no run (None): its figures are drawn without it.
    out = [] if headline is None else [
        ("loops", f"Force against time, displacement and velocity, {result.point_label(i_head)}",
         "The last cycle (the paper's Figs. 5-7).", lambda: plot_loops(headline.last_cycle())),
    ]
    groups = result.plan.groups()
    for label, stem, indices in groups:
        runs = [result.results[i] for i in indices if result.results[i] is not None]
        if not runs:
            continue
        frequency = runs[0].experiment.frequency
        out.append((f"damping_{stem}", f"Damping force at {label}",
                    "Damping force against displacement and velocity, the amplitudes as a family (the paper's Figs. 10-15).",
                    lambda runs=runs, f=frequency, label=label: plot_damping_family(runs, f, label)))
    out.append(("peak_damping", "Peak damping force against peak velocity",
                "Rebound and compression, one curve a " + ("road" if result.plan.roads else "frequency") + " (the paper's Figs. 16-18).",
                lambda: plot_peak_damping(summary, groups=[(label, indices) for label, _, indices in groups], title=result.unit.label())))
    if character is not None:
        out.append(("characteristic", f"Characteristic at {result.point_label(i_char)}",
                    "The force loop over the static gas-spring curve, and the force against velocity (the paper's Fig. 19).",
                    lambda: plot_characteristic(character, result.static.displacement, result.static.force)))
    out.append(("static", "Static force-deflection curve and stored energy",
                "The gas spring beside a linear spring (a torsion bar) with the same static load and mid-stroke rate (the paper's Figs. 1-2).",
                lambda: plot_static(result.static, lin_force, lin_energy)))
    return out


def figure_count(plan) -> int:
    """How many figures the report of ``plan`` draws."""
    return len(plan.groups()) + 4


def _number(value, scale: float, fmt: str) -> str:
    """A table cell: the value scaled and formatted, empty where it is missing (undefined, a failed solve)."""
    import pandas as pd

    return "" if value is None or pd.isna(value) else fmt.format(value * scale)


def validity_notes(result: PlanResult) -> list[str]:
    """One sentence a point outside the model's validity, naming the point as the
    plan states it (a road by its speed and wavelength, not only its frequency), in
    the wording of the result and its warning (`hydrogas.validity.reason`)."""
    return [f"{result.point_label(i)}: {row['invalid_reason'] or row['invalid_quantity']}" for i, row in result.invalid.iterrows()]


def write_test_plan(result: PlanResult, directory: "str | Path", progress: Callable[[str], None] | None = None) -> list[Path]:
    """Writes summary.csv, cycles.csv, the figures and report.html into ``directory``,
    all of them or, on a failure, none."""
    out = plan_folder(Path(directory))  # made on the first write if missing
    written = []
    with together():
        write_csv(result.summary, out / "summary.csv")
        write_csv(result.cycles(), out / "cycles.csv")
        written += [out / "summary.csv", out / "cycles.csv"]
        embedded = []
        for stem, title, caption, make in _figures(result):
            if progress:
                progress(stem)
            paths, item = save_embedded(make(), out, stem, title, caption)
            written += paths
            embedded.append(item)
        write_text_atomic(out / "report.html", _html(result, embedded))
    written.append(out / "report.html")
    return written


def save_embedded(fig, out: Path, stem: str, title: str, caption: str):
    """Saves ``fig`` as ``stem``.png and .svg in ``out``; returns the paths and the
    (stem, title, caption, base64 PNG) that `figures_html` embeds."""
    paths = save_figure(fig, out / stem, FIGURE_FORMATS)
    png = next(p for p in paths if p.suffix == ".png")
    return paths, (stem, title, caption, base64.b64encode(staged(png).read_bytes()).decode("ascii"))


def figures_html(figures) -> str:
    """The figures as self-contained ``<figure>`` elements (the PNG inline)."""
    e = html.escape
    return "".join(
        f'<figure id="{e(stem)}"><img src="data:image/png;base64,{data}" alt="{e(title)}"><figcaption><b>{e(title)}.</b> {e(caption)} '
        f'Also as <code>{e(stem)}.svg</code> and <code>{e(stem)}.png</code>.</figcaption></figure>'
        for stem, title, caption, data in figures
    )


#: The reports' style sheet (one look for every report hydrogas writes).
STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 1em 0; }
td, th { border: 1px solid #ccc; padding: 3px 6px; }
th { background: #f2f2f2; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
tr.bad td { background: #f4f4f4; color: #777; }
.warn { color: #8a4b00; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
"""


def html_page(title: str, body: str) -> str:
    """A whole self-contained HTML page around ``body``."""
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<style>{STYLE}</style></head>
<body>
{body}
</body></html>
"""


def _html(result: PlanResult, figures) -> str:
    e = html.escape
    unit = result.unit
    params = "".join(
        f"<tr><td><code>{e(p.key)}</code></td><td>{e(p.symbol)}</td><td class=n>{unit[p.key]:.6g}</td><td>{e(p.unit)}</td><td>{e(p.description)}</td></tr>"
        for p in parameter_table()
    )
    has_roads = "speed" in result.summary
    head = ("<th>v road [km/h]</th><th>wavelength [m]</th>" if has_roads else "") + "".join(f"<th>{e(h)}</th>" for _, h, _, _ in _SHOWN) + "<th>valid</th>"
    rows = []
    for _, row in result.summary.iterrows():
        cells = (f"<td class=n>{row['speed'] * 3.6:.3g}</td><td class=n>{row['wavelength']:.3g}</td>" if has_roads else "")
        cells += "".join(f"<td class=n>{_number(row[key], scale, fmt)}</td>" for key, _, scale, fmt in _SHOWN)
        cells += "<td>yes</td>" if row["valid"] else f"<td>no: {e(row.get('invalid_reason') or row['invalid_quantity'])}</td>"
        rows.append(f"<tr class={'ok' if row['valid'] else 'bad'}>{cells}</tr>")
    notes = validity_notes(result)
    undefined = [f"{result.point_label(i)}: {row['note']}" for i, row in result.summary.iterrows() if row.get("note")]
    validity = "".join(f"<p>{e(text)}</p>" for text in undefined) + (
        "<p>Every point stayed inside the model's validity (all absolute pressures above zero, all volumes positive).</p>"
        if not notes else
        "<p class=warn>" + f"{len(notes)} of {len(result.summary)} points left the model's validity; their rows are marked and their curves drawn dashed and grey. "
        "Real oil cannot hold a pressure below zero absolute: it releases air and cavitates (docs/physics.md section 6).</p><ul>"
        + "".join(f"<li>{e(n)}</li>" for n in notes) + "</ul>"
    )
    plan = result.plan
    roads = ""
    if plan.roads:
        roads = "<p>Frequencies from roads, f = v / a: " + ", ".join(
            f"{r.speed * 3.6:.3g} km/h on {r.wavelength:.3g} m = {r.frequency:.3g} Hz" for r in plan.roads) + ".</p>"
    figs = figures_html(figures)
    when = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    return html_page(f"hydrogas test plan: {unit.label()}", f"""<h1>Test plan of the {e(unit.label())}</h1>
<p>{e(unit.description.rstrip('.') + '.' if unit.description else '')} Model <code>{e(unit.model)}</code>, gas <code>{e(unit.gas)}</code>; {len(result.summary)} sine points, {plan.cycles} cycles each,
{plan.points_per_cycle} samples a cycle, read off the last cycle. Forces are positive in tension, displacements and
velocities in extension (the MTS convention); the damping force is the force minus the static force at the same
displacement. Made by hydrogas {e(__version__)} on {when}.</p>
<h2>Validity</h2>
{validity}
<h2>Summary</h2>
{roads}
<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>
<p>E/cycle: energy dissipated per cycle (the loop area); c eq = E / (pi omega A^2); |K*|: modulus of the first-harmonic
dynamic stiffness. All columns, in SI, are in <code>summary.csv</code>; the last cycle of every point in <code>cycles.csv</code>.</p>
<h2>Figures</h2>
{figs}
<h2>Unit parameters</h2>
<table><thead><tr><th>key</th><th>symbol</th><th>value</th><th>unit</th><th>description</th></tr></thead><tbody>{params}</tbody></table>
""")
