"""The ``hydrogas`` command: a thin dispatcher over the public API.

Each subcommand calls the functions a Python user would. Errors are one
line on stderr; exit codes: 0 done, 2 bad input, 3 the solver failed,
1 an internal error.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import re
import sys
from pathlib import Path

from . import __version__
from .errors import HydrogasError, SolverError

EXIT_INPUT, EXIT_SOLVER, EXIT_INTERNAL = 2, 3, 1


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def _overrides(pairs: list[str]) -> dict[str, str]:
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise HydrogasError(f"--set {pair!r}: expected KEY=VALUE, such as gas.pressure=12MPa")
        out[key.strip()] = value.strip()
    return out


def _load(args):
    from .parameters import load_unit

    return load_unit(args.unit, overrides=_overrides(args.set))


def check_output_file(path: str, what: str = "output") -> Path:
    """Fails before any work when ``path`` cannot be written."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise HydrogasError(f"{what} '{path}': is a folder, not a file")
    if not folder.is_dir():
        raise HydrogasError(f"{what} '{path}': the folder '{folder}' does not exist")
    if not os.access(folder, os.W_OK):
        raise HydrogasError(f"{what} '{path}': the folder '{folder}' is not writable")
    return p


def check_output_dir(path: str) -> Path:
    """Creates ``path`` if need be; fails before any work when it cannot be written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise HydrogasError(f"output '{path}': exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HydrogasError(f"output '{path}': cannot create the folder ({exc.strerror})") from None
    if not os.access(p, os.W_OK):
        raise HydrogasError(f"output '{path}': the folder is not writable")
    return p


def _summary(result) -> str:
    p = result.last_cycle().peaks()
    return (
        f"{result.unit_name} unit, sine {result.experiment.label()}, last of {result.cycles} cycles:\n"
        f"  peak force      rebound {p['force_rebound'] / 1e3:9.3f} kN   compression {p['force_compression'] / 1e3:9.3f} kN\n"
        f"  peak damping    rebound {p['damping_force_rebound'] / 1e3:9.3f} kN   compression {p['damping_force_compression'] / 1e3:9.3f} kN\n"
        f"  peak velocity   rebound {p['velocity_rebound']:9.3f} m/s  compression {p['velocity_compression']:9.3f} m/s\n"
        f"  p1 from {result.p1.min() / 1e6:.3f} to {result.p1.max() / 1e6:.3f} MPa, "
        f"p2 from {result.p2.min() / 1e6:.3f} to {result.p2.max() / 1e6:.3f} MPa"
        + (f"\n  gas temperature from {result.gas_temperature.min():.2f} to {result.gas_temperature.max():.2f} K"
           if "gas_temperature" in result.data else "")
    )


def cmd_simulate(args) -> int:
    from .experiment import Sine
    from .simulation import SolverSettings, simulate

    output = check_output_file(args.output)
    plot = check_output_file(args.plot, "plot") if args.plot else None
    unit = _load(args)
    sine = Sine(args.frequency, args.amplitude)
    unit._core.check_sine(sine.frequency, sine.amplitude)
    settings = SolverSettings(method=args.method) if args.rtol is None else SolverSettings(rtol=args.rtol, method=args.method)
    result = simulate(unit, sine, cycles=args.cycles, points_per_cycle=args.points_per_cycle, solver=settings)
    result.to_csv(output)
    if plot:
        from .plotting import plot_loops

        plot_loops(result.last_cycle(), plot)
    print(_summary(result))
    print(f"wrote {output}" + (f" and {plot}" if plot else ""))
    return 0


def split_list(text: str) -> list[str]:
    """``"10,20,30mm"`` -> ``["10 mm", "20 mm", "30 mm"]``: a unit on the last item
    applies to the bare numbers before it; an item with its own unit keeps it."""
    items = [i.strip() for i in text.split(",")]
    if any(not i for i in items):
        raise HydrogasError(f"{text!r}: an empty item in the list")
    match = re.match(r"^[-+0-9.eE]+\s*(.*)$", items[-1])
    unit = match.group(1).strip() if match else ""
    bare = re.compile(r"^[-+]?[0-9.]+([eE][-+]?[0-9]+)?$")
    return [f"{i} {unit}" if unit and bare.match(i) else i for i in items]


def _progress_bar(total: int, what: str):
    """A tqdm bar on a terminal, nothing elsewhere."""
    from tqdm import tqdm

    return tqdm(total=total, desc=what, unit="step", disable=not sys.stderr.isatty(), leave=False, file=sys.stderr)


def _plan(args):
    from .testplan import TestPlan

    common = {"cycles": args.cycles}
    if args.speeds or args.wavelengths:
        if not (args.speeds and args.wavelengths):
            raise HydrogasError("--speeds and --wavelengths go together")
        if args.frequencies is not None:
            raise HydrogasError("give either --frequencies or --speeds with --wavelengths, not both")
        return TestPlan.from_roads(split_list(args.speeds), split_list(args.wavelengths), split_list(args.amplitudes), **common)
    frequencies = args.frequencies if args.frequencies is not None else "1,2,3,4,5"
    return TestPlan(split_list(frequencies), split_list(args.amplitudes), **common)


def _run_plan(args) -> int:
    from .report import validity_notes, write_test_plan
    from .testplan import run_test_plan

    plan = _plan(args)
    if not (isinstance(plan.cycles, int) and plan.cycles >= 1):
        raise HydrogasError(f"cycles: must be a whole number of at least 1, got {plan.cycles}")
    unit = _load(args)
    for _, sine in plan.points():
        unit._core.check_sine(sine.frequency, sine.amplitude)
    out = check_output_dir(args.output)
    n_points = len(plan.frequencies) * len(plan.amplitudes)
    n_figures = len(set(plan.frequencies)) + 4
    with _progress_bar(n_points + n_figures, "test plan") as bar:
        state = {"done": 0}

        def simulated(done, total):
            bar.update(done - state["done"])
            state["done"] = done

        result = run_test_plan(unit, plan, progress=simulated)
        written = write_test_plan(result, out, progress=lambda stem: bar.update(1))
    s = result.summary
    print(f"{unit.name} unit: {len(s)} points, {len(plan.amplitudes)} amplitudes x {len(plan.frequencies)} frequencies, {plan.cycles} cycles each")
    print(f"  peak damping force: rebound up to {s['peak_damping_force_rebound_n'].max() / 1e3:.2f} kN, "
          f"compression down to {s['peak_damping_force_compression_n'].min() / 1e3:.2f} kN")
    print(f"wrote {len(written)} files to {out}: summary.csv, cycles.csv, report.html and the figures")
    notes = validity_notes(result)
    if notes:
        print(f"{len(notes)} of {len(s)} points are outside the model's validity (marked in summary.csv and the report):")
        for n in notes:
            print("  " + n)
    else:
        print("every point is inside the model's validity")
    return 0


def cmd_test_plan(args) -> int:
    return _run_plan(args)


def cmd_demo(args) -> int:
    """The main job: the paper's full plan on the unit, with its report."""
    args.frequencies, args.amplitudes, args.speeds, args.wavelengths, args.cycles = None, "10,20,30,40,50mm", None, None, 5
    return _run_plan(args)


def _mapping(text: str | None, what: str) -> dict[str, str]:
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


def _read_record(path: str, args):
    from .rigdata import read_mts793, read_table

    if not Path(path).is_file():
        raise HydrogasError(f"rig file '{path}': no such file")
    kind = args.format
    if kind == "auto":
        with open(path, encoding="utf-8", errors="replace") as handle:
            kind = "mts" if handle.read(7) == "MTS793|" else "csv"
    if kind == "mts":
        return read_mts793(path, channels=_mapping(args.channels, "--channels"), convention=args.convention)
    return read_table(path, columns=_mapping(args.columns, "--columns"), units=_mapping(args.units, "--units"),
                      convention=args.convention)


def _rig_options(p):
    p.add_argument("--format", choices=["auto", "mts", "csv"], default="auto", help="file kind (auto: by its first line)")
    p.add_argument("--channels", help="MTS channel names, e.g. 'displacement=LVDT,force=Load Cell'")
    p.add_argument("--columns", help="CSV column names, e.g. 'time=t,displacement=x,force=F'")
    p.add_argument("--units", help="CSV units, e.g. 'displacement=mm,force=kN' (default SI)")
    p.add_argument("--convention", choices=["mts", "compression-positive"], default="mts",
                   help="the file's signs (mts: extension and tension positive, as the product's)")


def cmd_compare(args) -> int:
    import pandas as pd

    from .compare import compare, plot_comparison
    from .plotting import save_figure
    from .report import _csv

    unit = _load(args)
    records = [_read_record(p, args) for p in args.files]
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
    _csv(table, out / "comparison.csv")
    for row in rows:
        print(f"{Path(row['file']).name}: {row['frequency_hz']:.3g} Hz, {row['steady_cycles']} steady cycles, "
              f"NRMS force error {100 * row['nrms_force_error']:.2f} %, peak error rebound {row['peak_force_error_rebound_n'] / 1e3:+.3f} kN "
              f"compression {row['peak_force_error_compression_n'] / 1e3:+.3f} kN, energy/cycle measured "
              f"{row['energy_per_cycle_measured_j']:.1f} J simulated {row['energy_per_cycle_simulated_j']:.1f} J")
        if not row["valid"]:
            print(f"  the simulation left the model's validity: {row['invalid_quantity']} at t = {row['invalid_time_s']:.4f} s")
    print(f"wrote {out / 'comparison.csv'} and {len(rows)} figure(s)")
    return 0


def _parse_bounds(items: list[str] | None) -> dict[str, tuple[str, str]]:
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

    from .compare import compare, plot_comparison
    from .fit import fit
    from .plotting import save_figure
    from .files import write_text_atomic
    from .report import _csv

    unit = _load(args)
    params = [p.strip() for p in args.params.split(",") if p.strip()]
    bounds = _parse_bounds(args.bounds)
    for key in bounds:
        if key not in params:
            raise HydrogasError(f"--bounds {key}: not among --params")
    records = [_read_record(p, args) for p in args.files]
    out = check_output_dir(args.output)
    with _progress_bar(60, "fit") as bar:
        result = fit(unit, records, params, bounds=bounds, loss=args.loss, progress=lambda n: bar.update(1))
    rows = [{"parameter": e.key, "initial": e.initial, "estimate": e.value, "ci95_low": e.low, "ci95_high": e.high} for e in result.estimates]
    _csv(pd.DataFrame(rows), out / "estimates.csv")
    keys = [e.key for e in result.estimates]
    _csv(pd.DataFrame(result.correlation, index=keys, columns=keys).reset_index(names="parameter"), out / "correlation.csv")
    errors = [{"file": r.source, "rms_error_before": b, "rms_error_after": a} for r, b, a in zip(records, result.rms_before, result.rms_after)]
    _csv(pd.DataFrame(errors), out / "errors.csv")
    for label, which in (("before", unit), ("after", result.unit)):
        comparisons = [compare(which, r) for r in records]
        _csv(pd.DataFrame([{"file": c.record.source, **c.metrics} for c in comparisons]), out / f"comparison_{label}.csv")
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


def cmd_gas_spring(args) -> int:
    import numpy as np

    from . import gas_spring
    from .plotting import save_figure
    from .report import _csv

    unit = _load(args)
    gamma = None if args.real_gas else args.gamma
    frequencies = np.logspace(-2, math.log10(30.0), 25)
    gas_spring.gas_loop(unit, 1.0, args.amplitude, args.time_constant, gamma=gamma, temperature=args.temperature,
                        cycles=1, points_per_cycle=8)  # checks every input before the sweep
    out = check_output_dir(args.output)
    table = gas_spring.response(unit, frequencies, args.time_constant, gamma=gamma, temperature=args.temperature)
    _csv(table, out / "gas_spring.csv")
    loops, stiffness = gas_spring.plot_gas_spring(unit, args.time_constant, args.amplitude, table, gamma=gamma,
                                                  temperature=args.temperature)
    save_figure(loops, out / "gas_spring_loops", ("png", "svg"))
    save_figure(stiffness, out / "gas_spring_stiffness", ("png", "svg"))
    iso, adi = gas_spring.limits(unit, gamma, args.temperature)
    peak = table.loc[table["loss_angle_deg"].idxmax()]
    print(f"gas spring of the {unit.name} unit: rate {iso / 1e3:.1f} kN/m isothermal to {adi / 1e3:.1f} kN/m adiabatic; "
          f"largest loss angle {peak['loss_angle_deg']:.2f} deg at {peak['frequency_hz']:.3g} Hz")
    print(f"wrote {out / 'gas_spring.csv'} and the figures")
    return 0


def cmd_params_show(args) -> int:
    from .parameters import gas_parameter_table, parameter_table, spec_of

    unit = _load(args)
    keys = [p.key for p in parameter_table(unit.model)]
    if unit.gas != "polytropic":
        keys = [k for k in keys if k != "gas.polytropic_index" or k in unit.values]
        keys += [p.key for p in gas_parameter_table() if unit.gas == "thermal" or p.key != "gas.heat_capacity_ratio"]
    keys += sorted(k for k in unit.values if k not in keys)
    rows = []
    for key in keys:
        spec = spec_of(key, unit.model)
        value = unit[key]
        if key.startswith("valve.") and key.endswith(".direction"):
            shown = "compression" if value > 0 else "rebound"
        else:
            shown = f"{value:.6g}" if math.isfinite(value) else ("inf" if math.isinf(value) else "none")
        note = " (unused by this gas model)" if key == "gas.polytropic_index" and unit.gas != "polytropic" else ""
        rows.append((key, spec.symbol, shown, spec.unit, spec.description + ("" if key in unit.values else " (default)") + note))
    widths = [max(len(r[i]) for r in rows + [("key", "symbol", "value", "unit", "")]) for i in range(4)]
    gas = "" if unit.gas == "polytropic" else f", gas model {unit.gas}"
    print(f"# {unit.name} ({unit.model} model{gas}){' - ' + unit.description if unit.description else ''}")
    print(f"{'key':<{widths[0]}}  {'symbol':<{widths[1]}}  {'value':>{widths[2]}}  {'unit':<{widths[3]}}  description")
    for r in rows:
        print(f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:>{widths[2]}}  {r[3]:<{widths[3]}}  {r[4]}")
    lo, hi = unit.stroke()
    print(f"# stroke: {lo * 1e3:.1f} mm (compression) to {hi * 1e3:.1f} mm (extension)")
    return 0


def cmd_params_list(args) -> int:
    from .parameters import available_units, load_unit

    for name in available_units():
        unit = load_unit(name)
        print(f"{name:12s} {unit.model:8s} {unit.description}")
    return 0


def _version() -> str:
    return f"hydrogas {__version__} (Python {platform.python_version()}, {platform.system()} {platform.machine()})"


def _unit_options(p):
    p.add_argument("--unit", default="bmr", help="built-in unit name or parameter file (TOML); default bmr")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help='override a parameter, e.g. "gas.pressure=12 MPa"')


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hydrogas", description="Simulator for hydro-gas suspension units.")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("simulate", help="run a sine test and write its traces as CSV")
    _unit_options(p)
    p.add_argument("--frequency", required=True, help="Hz (a unit may follow: 2Hz)")
    p.add_argument("--amplitude", required=True, help="m, or with a unit: 25mm")
    p.add_argument("--cycles", type=int, default=5)
    p.add_argument("--points-per-cycle", type=int, default=720)
    p.add_argument("--rtol", type=float, default=None, help="relative tolerance of the solver")
    p.add_argument("--method", default="rodas4p", help="the integrator: rodas4p (default) or rodas4")
    p.add_argument("--output", required=True, help="CSV file to write")
    p.add_argument("--plot", help="also draw the last cycle's loops to this PNG")
    p.set_defaults(run=cmd_simulate)

    p = sub.add_parser("test-plan", help="run a frequency x amplitude plan and write its tables, figures and report")
    _unit_options(p)
    p.add_argument("--frequencies", help="comma-separated, Hz (default the paper's 1,2,3,4,5)")
    p.add_argument("--amplitudes", default="10,20,30,40,50mm", help="comma-separated; a unit on the last applies to all (default 10,20,30,40,50mm)")
    p.add_argument("--speeds", help="road speeds, e.g. 5,10,20km/h (with --wavelengths: f = v / a)")
    p.add_argument("--wavelengths", help="road wavelengths, e.g. 2,4m")
    p.add_argument("--cycles", type=int, default=5)
    p.add_argument("--output", required=True, help="folder to write into (made if missing)")
    p.set_defaults(run=cmd_test_plan)

    p = sub.add_parser("compare", help="simulate the motion of rig files and compare the forces over their steady cycles")
    _unit_options(p)
    p.add_argument("files", nargs="+", metavar="FILE", help="MTS 793 data files or CSV files")
    _rig_options(p)
    p.add_argument("--skip-cycles", type=float, default=1.0, help="start-up cycles left out of the comparison (default 1)")
    p.add_argument("--output", required=True, help="folder for comparison.csv and the overlay figures")
    p.set_defaults(run=cmd_compare)

    p = sub.add_parser("fit", help="identify a unit's parameters from rig files (bounded least squares)")
    _unit_options(p)
    p.add_argument("files", nargs="+", metavar="FILE", help="MTS 793 data files or CSV files")
    p.add_argument("--params", required=True, help="comma-separated keys to fit, e.g. gas.pressure,oil.bulk_modulus")
    p.add_argument("--bounds", action="append", metavar="KEY=LO:HI", help="bounds of a fitted key (default a factor of 3 either way)")
    p.add_argument("--loss", default="linear", help="linear, soft_l1, huber, cauchy or arctan (robust to outliers)")
    _rig_options(p)
    p.add_argument("--output", required=True, help="folder for fitted.toml, the tables and the figures")
    p.set_defaults(run=cmd_fit)

    p = sub.add_parser("gas-spring", help="the gas spring alone with heat transfer: loops, dynamic stiffness, loss angle")
    _unit_options(p)
    p.add_argument("--time-constant", default="1.5 s", help="thermal time constant (default 1.5 s)")
    p.add_argument("--gamma", type=float, default=1.4, help="heat capacity ratio of the ideal gas (nitrogen 1.4)")
    p.add_argument("--real-gas", action="store_true", help="real-gas nitrogen (reference equation of state) instead of the ideal gas")
    p.add_argument("--temperature", default="293.15 K", help="charge and wall temperature")
    p.add_argument("--amplitude", default="25 mm", help="travel of the loops figure")
    p.add_argument("--output", required=True)
    p.set_defaults(run=cmd_gas_spring)

    p = sub.add_parser("demo", help="the main job: the paper's plan on the BMR unit, with its report")
    _unit_options(p)
    p.add_argument("--output", default="out", help="folder for the tables, figures and report (default out)")
    p.set_defaults(run=cmd_demo)

    params = sub.add_parser("params", help="parameter sets")
    psub = params.add_subparsers(dest="params_command", required=True, parser_class=_Parser)
    p = psub.add_parser("show", help="print a unit's parameter table with units")
    p.add_argument("unit", nargs="?", default="bmr", help="built-in unit name or parameter file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a parameter")
    p.set_defaults(run=cmd_params_show)
    p = psub.add_parser("list", help="list the built-in units")
    p.set_defaults(run=cmd_params_list)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except SolverError as exc:
        print(f"hydrogas: error: {exc}", file=sys.stderr)
        return EXIT_SOLVER
    except HydrogasError as exc:
        print(f"hydrogas: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:  # the reader (head, less) left early: not an error of ours
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("hydrogas: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place that turns a bug into one line
        if os.environ.get("HYDROGAS_DEBUG"):
            raise
        print(f"hydrogas: internal error: {type(exc).__name__}: {exc} (HYDROGAS_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
