"""``hydrogas fv``: the force-velocity test, one sine per peak velocity at a fixed stroke."""

from __future__ import annotations

from ..errors import HydrogasError
from .common import (check_output_dir, load_from_args, solver_from_args, solver_options, split_list, strict_option,
                     unit_options)


def cmd_fv(args) -> int:
    from ..experiment import Sine
    from ..fv import plot_fv, velocity_sweep
    from ..plotting import save_figure
    from ..report import write_csv
    from ..simulation import check_step_budget

    settings = solver_from_args(args)
    velocities = split_list(args.velocities)
    sines = [Sine.from_peak_velocity(v, args.stroke) for v in velocities]
    if not (isinstance(args.cycles, int) and args.cycles >= 1):
        raise HydrogasError(f"cycles: must be a whole number of at least 1, got {args.cycles}")
    unit = load_from_args(args)
    for s in sines:
        unit._core.check_sine(s.frequency, s.amplitude)
    check_step_budget(unit, max(sines, key=lambda s: s.peak_velocity), args.cycles, settings)
    out = check_output_dir(args.output)
    table = velocity_sweep(unit, velocities, args.stroke, cycles=args.cycles, points_per_cycle=args.points_per_cycle, solver=settings)
    write_csv(table, out / "fv.csv")
    save_figure(plot_fv(table), out / "fv", ("png", "svg"))
    print(f"F-v test of the {unit.name} unit, stroke {sines[0].stroke * 1e3:g} mm, {len(table)} peak velocities, "
          f"last of {args.cycles} cycles each; solver {settings.describe()}")
    print("  v [m/s]   f [Hz]   rebound [kN]   compression [kN]")
    for _, row in table.iterrows():
        mark = "" if row["valid"] else "   outside the model's validity"
        print(f"  {row['peak_velocity']:7.3f}  {row['frequency']:7.3f}  {row['peak_damping_force_rebound'] / 1e3:13.3f}"
              f"  {row['peak_damping_force_compression'] / 1e3:17.3f}{mark}")
    print(f"wrote {out / 'fv.csv'}, fv.png and fv.svg")
    return 0


def register(sub) -> None:
    p = sub.add_parser("fv", help="the force-velocity test: one sine per peak velocity at a fixed stroke, its table and curve")
    unit_options(p)
    p.add_argument("--velocities", default="0.05,0.1,0.2,0.3,0.5,0.8,1.0m/s",
                   help="peak velocities, comma-separated; a unit on the last applies to all (default 0.05,0.1,0.2,0.3,0.5,0.8,1.0m/s)")
    p.add_argument("--stroke", default="50mm", help="end-to-end travel of every sine, twice its amplitude (default 50mm)")
    p.add_argument("--cycles", type=int, default=5, help="periods each sine runs (default 5); the last is read off")
    p.add_argument("--points-per-cycle", type=int, default=720, help="samples a period (default 720)")
    solver_options(p)
    strict_option(p)
    p.add_argument("--output", required=True, help="folder for fv.csv and the F-v figure (made if missing; required)")
    p.set_defaults(run=cmd_fv)
