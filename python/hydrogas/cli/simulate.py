"""``hydrogas simulate``: one sine test, its traces as CSV."""

from __future__ import annotations

from .common import check_output_file, load_from_args, unit_options


def summary(result) -> str:
    p = result.last_cycle().peaks()
    return (
        f"{result.label()}, last of {result.cycles} cycles:\n"
        f"  peak force      rebound {p['peak_force_rebound'] / 1e3:9.3f} kN   compression {p['peak_force_compression'] / 1e3:9.3f} kN\n"
        f"  peak damping    rebound {p['peak_damping_force_rebound'] / 1e3:9.3f} kN   compression {p['peak_damping_force_compression'] / 1e3:9.3f} kN\n"
        f"  peak velocity   rebound {p['peak_velocity_rebound']:9.3f} m/s  compression {p['peak_velocity_compression']:9.3f} m/s\n"
        f"  p1 from {result.p1.min() / 1e6:.3f} to {result.p1.max() / 1e6:.3f} MPa, "
        f"p2 from {result.p2.min() / 1e6:.3f} to {result.p2.max() / 1e6:.3f} MPa"
        + (f"\n  gas temperature from {result.gas_temperature.min():.2f} to {result.gas_temperature.max():.2f} K"
           if "gas_temperature" in result.data else "")
    )


def cmd_simulate(args) -> int:
    from ..experiment import Sine
    from ..simulation import SolverSettings, simulate

    from ..tables import output_format

    output = check_output_file(args.output)
    output_format(output)  # .csv or .parquet, refused before any work otherwise
    plot = check_output_file(args.plot, "plot") if args.plot else None
    unit = load_from_args(args)
    sine = Sine(args.frequency, args.amplitude)
    unit._core.check_sine(sine.frequency, sine.amplitude)
    settings = SolverSettings(method=args.method) if args.rtol is None else SolverSettings(rtol=args.rtol, method=args.method)
    result = simulate(unit, sine, cycles=args.cycles, points_per_cycle=args.points_per_cycle, solver=settings)
    result.write(output)
    if plot:
        from ..plotting import plot_loops

        plot_loops(result.last_cycle(), plot)
    print(summary(result))
    print(f"wrote {output}" + (f" and {plot}" if plot else ""))
    return 0


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run a sine test and write its traces (CSV or Parquet, with their metadata)")
    unit_options(p)
    p.add_argument("--frequency", required=True, help="Hz (a unit may follow: 2Hz)")
    p.add_argument("--amplitude", required=True, help="m, or with a unit: 25mm")
    p.add_argument("--cycles", type=int, default=5)
    p.add_argument("--points-per-cycle", type=int, default=720)
    p.add_argument("--rtol", type=float, default=None, help="relative tolerance of the solver")
    p.add_argument("--method", default="rodas4p", help="the integrator: rodas4p (default) or rodas4")
    p.add_argument("--output", required=True,
                   help="file to write, by its suffix: .csv (a '# key: value' metadata header, then the columns) or .parquet")
    p.add_argument("--plot", help="also draw the last cycle's loops to this PNG")
    p.set_defaults(run=cmd_simulate)
