"""The ``hydrogas`` command: a thin dispatcher over the public API.

Each subcommand calls the functions a Python user would. Errors are one
line on stderr; exit codes: 0 done, 2 bad input, 3 the solver failed,
1 an internal error.
"""

from __future__ import annotations

import argparse
import os
import platform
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
    )


def cmd_simulate(args) -> int:
    from .experiment import Sine
    from .simulation import SolverSettings, simulate

    output = check_output_file(args.output)
    plot = check_output_file(args.plot, "plot") if args.plot else None
    unit = _load(args)
    sine = Sine(args.frequency, args.amplitude)
    unit._core.check_sine(sine.frequency, sine.amplitude)
    settings = SolverSettings(rtol=args.rtol) if args.rtol is not None else SolverSettings()
    result = simulate(unit, sine, cycles=args.cycles, points_per_cycle=args.points_per_cycle, solver=settings)
    result.to_csv(output)
    if plot:
        from .plotting import plot_loops

        plot_loops(result.last_cycle(), plot)
    print(_summary(result))
    print(f"wrote {output}" + (f" and {plot}" if plot else ""))
    return 0


def cmd_demo(args) -> int:
    from .experiment import Sine
    from .plotting import plot_loops
    from .simulation import simulate

    out = check_output_dir(args.output)
    unit = _load(args)
    result = simulate(unit, Sine(2.0, 0.025), cycles=5, points_per_cycle=720)
    result.to_csv(out / "bmr_2hz_25mm.csv")
    plot_loops(result.last_cycle(), out / "bmr_2hz_25mm.png")
    print(_summary(result))
    print(f"wrote {out / 'bmr_2hz_25mm.csv'} and {out / 'bmr_2hz_25mm.png'}")
    return 0


def cmd_params_show(args) -> int:
    from .parameters import parameter_table

    unit = _load(args)
    rows = [(p.key, p.symbol, f"{unit[p.key]:.6g}", p.unit, p.description) for p in parameter_table()]
    widths = [max(len(r[i]) for r in rows + [("key", "symbol", "value", "unit", "")]) for i in range(4)]
    print(f"# {unit.name} ({unit.model} model){' - ' + unit.description if unit.description else ''}")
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
    p.add_argument("--output", required=True, help="CSV file to write")
    p.add_argument("--plot", help="also draw the last cycle's loops to this PNG")
    p.set_defaults(run=cmd_simulate)

    p = sub.add_parser("demo", help="the main job: the BMR unit at 2 Hz / 25 mm, summary and figure")
    _unit_options(p)
    p.add_argument("--output", default="out", help="folder for the CSV and PNG (default out)")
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
