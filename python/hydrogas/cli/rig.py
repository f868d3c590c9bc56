"""``hydrogas compare`` and ``hydrogas fit``: rig records against the model, and parameters identified from them."""

from __future__ import annotations

from pathlib import Path

from ..errors import HydrogasError
from .common import check_output_dir, load_from_args, progress_bar, solver_options, unit_options


def mapping(text: str | None, what: str) -> dict[str, str]:
    """``"time=t,force=load"`` -> ``{"time": "t", "force": "load"}`` for time, displacement, force."""
    out = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or key not in ("time", "displacement", "force") or not value.strip():
            raise HydrogasError(f"{what} {item!r}: expected time=..., displacement=... or force=...")
        out[key] = value.strip()
    return out


def read_record(path: str, args):
    from ..rigdata import read_mts793, read_table

    if not Path(path).is_file():
        raise HydrogasError(f"rig file '{path}': no such file")
    kind = args.format
    if kind == "auto":
        with open(path, encoding="utf-8", errors="replace") as handle:
            kind = "mts" if handle.read(7) == "MTS793|" else "csv"
    if kind == "mts":
        return read_mts793(path, channels=mapping(args.channels, "--channels"), convention=args.convention)
    return read_table(path, columns=mapping(args.columns, "--columns"), units=mapping(args.units, "--units"),
                      convention=args.convention)


def rig_options(p):
    p.add_argument("--format", choices=["auto", "mts", "csv"], default="auto", help="file kind (auto: by its first line)")
    p.add_argument("--channels", help="MTS channel names, e.g. 'displacement=LVDT,force=Load Cell' (default: the MTS 793 names)")
    p.add_argument("--columns", help="CSV column names, e.g. 'time=t,displacement=x,force=F' (default: time, displacement, force)")
    p.add_argument("--units", help="CSV units, e.g. 'displacement=mm,force=kN' (default: SI)")
    p.add_argument("--convention", choices=["mts", "compression-positive"], default="mts",
                   help="the file's signs (mts: extension and tension positive, as the product's)")


def cmd_compare(args) -> int:
    import pandas as pd

    from ..compare import compare, plot_comparison
    from ..plotting import save_figure
    from ..report import write_csv

    unit = load_from_args(args)
    records = [read_record(p, args) for p in args.files]
    for r in records:
        lo, hi = unit.stroke()
        if r.displacement.min() <= lo or r.displacement.max() >= hi:
            raise HydrogasError(f"{r.source}: the record's travel leaves the unit's stroke ({lo * 1e3:.1f} to {hi * 1e3:.1f} mm)")
    out = check_output_dir(args.output)
    rows = []
    for r in records:
        c = compare(unit, r, skip_cycles=args.skip_cycles)
        stem = Path(r.source).stem
        save_figure(plot_comparison(c), out / f"compare_{stem}", ("png", "svg"))
        rows.append({"file": r.source, **c.metrics})
    table = pd.DataFrame(rows)
    write_csv(table, out / "comparison.csv")
    for row in rows:
        print(f"{Path(row['file']).name}: {row['frequency']:.3g} Hz, {row['steady_cycles']} steady cycles, "
              f"NRMS force error {100 * row['nrms_force_error']:.2f} %, peak error rebound {row['peak_force_error_rebound'] / 1e3:+.3f} kN "
              f"compression {row['peak_force_error_compression'] / 1e3:+.3f} kN, energy/cycle measured "
              f"{row['energy_per_cycle_measured']:.1f} J simulated {row['energy_per_cycle_simulated']:.1f} J")
        if not row["valid"]:
            print(f"  the simulation left the model's validity: {row['invalid_quantity']} at t = {row['invalid_time']:.4f} s")
    print(f"wrote {out / 'comparison.csv'} and {len(rows)} figure(s)")
    return 0


def parse_bounds(items: list[str] | None) -> dict[str, tuple[str, str]]:
    out = {}
    for item in items or []:
        key, sep, rng = item.partition("=")
        lo, sep2, hi = rng.partition(":")
        if not sep or not sep2 or not key.strip() or not lo.strip() or not hi.strip():
            raise HydrogasError(f"--bounds {item!r}: expected KEY=LO:HI, such as gas.pressure=8MPa:12MPa")
        out[key.strip()] = (lo.strip(), hi.strip())
    return out


def cmd_fit(args) -> int:
    import pandas as pd

    from ..compare import compare, plot_comparison
    from ..fit import fit
    from ..plotting import save_figure
    from ..files import write_text_atomic
    from ..report import write_csv

    unit = load_from_args(args)
    params = [p.strip() for p in args.params.split(",") if p.strip()]
    bounds = parse_bounds(args.bounds)
    for key in bounds:
        if key not in params:
            raise HydrogasError(f"--bounds {key}: not among --params")
    records = [read_record(p, args) for p in args.files]
    out = check_output_dir(args.output)
    with progress_bar(60, "fit") as bar:
        result = fit(unit, records, params, bounds=bounds, loss=args.loss, progress=lambda n: bar.update(1))
    rows = [{"parameter": e.key, "initial": e.initial, "estimate": e.value, "ci95_low": e.low, "ci95_high": e.high} for e in result.estimates]
    write_csv(pd.DataFrame(rows), out / "estimates.csv")
    keys = [e.key for e in result.estimates]
    write_csv(pd.DataFrame(result.correlation, index=keys, columns=keys).reset_index(names="parameter"), out / "correlation.csv")
    errors = [{"file": r.source, "rms_error_before": b, "rms_error_after": a} for r, b, a in zip(records, result.rms_before, result.rms_after)]
    write_csv(pd.DataFrame(errors), out / "errors.csv")
    for label, which in (("before", unit), ("after", result.unit)):
        comparisons = [compare(which, r) for r in records]
        write_csv(pd.DataFrame([{"file": c.record.source, **c.metrics} for c in comparisons]), out / f"comparison_{label}.csv")
        if label == "after":
            for c in comparisons:
                save_figure(plot_comparison(c), out / f"fit_{Path(c.record.source).stem}", ("png", "svg"))
    write_text_atomic(out / "fitted.toml", result.unit.to_toml())
    print(f"fitted {', '.join(params)} to {len(records)} record(s) in {result.evaluations} evaluations:")
    for e in result.estimates:
        print(f"  {e.key:32s} {e.value:.6g}  (95 % interval {e.low:.6g} to {e.high:.6g}; started at {e.initial:.6g})")
    for r, b, a in zip(records, result.rms_before, result.rms_after):
        print(f"  {Path(r.source).name}: RMS force error {100 * b:.2f} % -> {100 * a:.2f} % of its range")
    for w in result.warnings:
        print(f"warning: {w}")
    print(f"wrote {out / 'fitted.toml'} (for --unit), estimates.csv, correlation.csv, errors.csv, "
          "comparison_before.csv, comparison_after.csv and the figures")
    return 0


def register(sub) -> None:
    p = sub.add_parser("compare", help="simulate the motion of rig files and compare the forces over their steady cycles")
    unit_options(p)
    p.add_argument("files", nargs="+", metavar="FILE", help="MTS 793 data files or CSV files")
    rig_options(p)
    p.add_argument("--skip-cycles", type=float, default=1.0, help="start-up cycles left out of the comparison (default 1)")
    solver_options(p)
    p.add_argument("--output", required=True, help="folder for comparison.csv and the overlay figures (required)")
    p.set_defaults(run=cmd_compare)


    p = sub.add_parser("fit", help="identify a unit's parameters from rig files (bounded least squares)")
    unit_options(p)
    p.add_argument("files", nargs="+", metavar="FILE", help="MTS 793 data files or CSV files")
    p.add_argument("--params", required=True, help="comma-separated keys to fit, e.g. gas.pressure,oil.bulk_modulus (required)")
    p.add_argument("--bounds", action="append", metavar="KEY=LO:HI", help="bounds of a fitted key (repeatable; default: a factor of 3 either way)")
    p.add_argument("--loss", default="linear", help="linear, soft_l1, huber, cauchy or arctan (robust to outliers)")
    rig_options(p)
    solver_options(p)
    p.add_argument("--output", required=True, help="folder for fitted.toml, the tables and the figures (required)")
    p.set_defaults(run=cmd_fit)
