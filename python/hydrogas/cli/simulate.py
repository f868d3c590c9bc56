"""``hydrogas simulate``: one sine test, its traces as CSV."""

from __future__ import annotations

import sys

from .common import check_figure_file, check_output_file, load_from_args, unit_options


def summary(result) -> str:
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
    from ..experiment import Sine
    from ..simulation import SolverSettings, simulate

    output = check_output_file(args.output)
    plot = check_figure_file(args.plot, "plot") if args.plot else None
    unit = load_from_args(args)
    sine = Sine(args.frequency, args.amplitude)
    unit._core.check_sine(sine.frequency, sine.amplitude)
    settings = SolverSettings(method=args.method) if args.rtol is None else SolverSettings(rtol=args.rtol, method=args.method)
    result = simulate(unit, sine, cycles=args.cycles, points_per_cycle=args.points_per_cycle, solver=settings)
    result.to_csv(output)
    if plot:
        from ..plotting import plot_loops

        plot_loops(result.last_cycle(), plot)
    info = sys.stderr if args.output == "-" else sys.stdout  # "-": the CSV has standard output to itself
    print(summary(result), file=info)
    print(f"wrote {output}" + (f" and {plot}" if plot else ""), file=info)
    return 0


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run a sine test and write its traces as CSV")
    unit_options(p)
    p.add_argument("--frequency", required=True, help="Hz (a unit may follow: 2Hz)")
    p.add_argument("--amplitude", required=True, help="m, or with a unit: 25mm")
    p.add_argument("--cycles", type=int, default=5)
    p.add_argument("--points-per-cycle", type=int, default=720)
    p.add_argument("--rtol", type=float, default=None, help="relative tolerance of the solver")
    p.add_argument("--method", default="rodas4p", help="the integrator: rodas4p (default) or rodas4")
    p.add_argument("--output", required=True, help="CSV file to write ('-': standard output)")
    p.add_argument("--plot", help="also draw the last cycle's loops to this PNG")
    p.set_defaults(run=cmd_simulate)
