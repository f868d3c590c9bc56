"""``hydrogas gas-spring``: the gas charge alone with heat transfer."""

from __future__ import annotations

import math

from .common import check_output_dir, load_from_args, solver_from_args, solver_options, strict_option, unit_options


def cmd_gas_spring(args) -> int:
    import numpy as np

    from .. import gas_spring
    from ..plotting import save_figure
    from ..report import write_csv

    from ..errors import HydrogasError

    settings = solver_from_args(args, default=gas_spring.GAS_SPRING_SOLVER)
    unit = load_from_args(args)
    if args.real_gas and args.gamma is not None:
        raise HydrogasError("--gamma: belongs to the ideal gas; real-gas nitrogen's heat capacity ratio follows from its "
                            "equation of state (leave out --gamma or --real-gas)")
    gamma = None if args.real_gas else (1.4 if args.gamma is None else args.gamma)
    gas_spring.check_charge(unit, gamma, args.temperature, args.time_constant)
    frequencies = np.logspace(-2, math.log10(30.0), 25)
    gas_spring.gas_loop(unit, 1.0, args.amplitude, args.time_constant, gamma=gamma, temperature=args.temperature,
                        cycles=1, points_per_cycle=8, solver=settings, _warn=False)  # checks every input before the sweep
    out = check_output_dir(args.output)
    table = gas_spring.response(unit, frequencies, args.time_constant, gamma=gamma, temperature=args.temperature, solver=settings)
    write_csv(table, out / "gas_spring.csv")
    loops, stiffness = gas_spring.plot_gas_spring(unit, args.time_constant, args.amplitude, table, gamma=gamma,
                                                  temperature=args.temperature, solver=settings)
    save_figure(loops, out / "gas_spring_loops", ("png", "svg"))
    save_figure(stiffness, out / "gas_spring_stiffness", ("png", "svg"))
    iso, adi = gas_spring.limits(unit, gamma, args.temperature, settings)
    peak = table.loc[table["loss_angle"].idxmax()]
    print(f"gas spring of the {unit.name} unit: rate {iso / 1e3:.1f} kN/m isothermal to {adi / 1e3:.1f} kN/m adiabatic; "
          f"largest loss angle {peak['loss_angle']:.2f} deg at {peak['frequency']:.3g} Hz")
    print(f"  solver {settings.describe()}")
    print(f"wrote {out / 'gas_spring.csv'} and the figures")
    return 0


def register(sub) -> None:
    p = sub.add_parser("gas-spring", help="the gas spring alone with heat transfer: loops, dynamic stiffness, loss angle")
    unit_options(p)
    p.add_argument("--time-constant", default="1.5 s", help="thermal time constant (default 1.5 s)")
    p.add_argument("--gamma", type=float, default=None,
                   help="heat capacity ratio of the ideal gas, in (1, 1.67] (default 1.4, nitrogen's); not with --real-gas")
    p.add_argument("--real-gas", action="store_true",
                   help="real-gas nitrogen (reference equation of state, 200 to 700 K) instead of the ideal gas (default: off)")
    p.add_argument("--temperature", default="293.15 K", help="charge and wall temperature (default 293.15 K)")
    p.add_argument("--amplitude", default="25 mm", help="travel of the loops figure (default 25 mm)")
    solver_options(p)
    strict_option(p)
    p.add_argument("--output", required=True, help="folder for gas_spring.csv and the figures (made if missing; required)")
    p.set_defaults(run=cmd_gas_spring)
