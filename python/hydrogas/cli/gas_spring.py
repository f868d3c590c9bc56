"""``hydrogas gas-spring``: the gas charge alone with heat transfer."""

from __future__ import annotations

import math

from .common import check_output_dir, load_from_args, unit_options


def cmd_gas_spring(args) -> int:
    import numpy as np

    from .. import gas_spring
    from ..plotting import save_figure
    from ..report import write_csv

    unit = load_from_args(args)
    gamma = None if args.real_gas else args.gamma
    frequencies = np.logspace(-2, math.log10(30.0), 25)
    gas_spring.gas_loop(unit, 1.0, args.amplitude, args.time_constant, gamma=gamma, temperature=args.temperature,
                        cycles=1, points_per_cycle=8)  # checks every input before the sweep
    out = check_output_dir(args.output)
    table = gas_spring.response(unit, frequencies, args.time_constant, gamma=gamma, temperature=args.temperature)
    write_csv(table, out / "gas_spring.csv")
    loops, stiffness = gas_spring.plot_gas_spring(unit, args.time_constant, args.amplitude, table, gamma=gamma,
                                                  temperature=args.temperature)
    save_figure(loops, out / "gas_spring_loops", ("png", "svg"))
    save_figure(stiffness, out / "gas_spring_stiffness", ("png", "svg"))
    iso, adi = gas_spring.limits(unit, gamma, args.temperature)
    peak = table.loc[table["loss_angle"].idxmax()]
    print(f"gas spring of the {unit.name} unit: rate {iso / 1e3:.1f} kN/m isothermal to {adi / 1e3:.1f} kN/m adiabatic; "
          f"largest loss angle {peak['loss_angle']:.2f} deg at {peak['frequency']:.3g} Hz")
    print(f"wrote {out / 'gas_spring.csv'} and the figures")
    return 0


def register(sub) -> None:
    p = sub.add_parser("gas-spring", help="the gas spring alone with heat transfer: loops, dynamic stiffness, loss angle")
    unit_options(p)
    p.add_argument("--time-constant", default="1.5 s", help="thermal time constant (default 1.5 s)")
    p.add_argument("--gamma", type=float, default=1.4, help="heat capacity ratio of the ideal gas (nitrogen 1.4)")
    p.add_argument("--real-gas", action="store_true", help="real-gas nitrogen (reference equation of state) instead of the ideal gas")
    p.add_argument("--temperature", default="293.15 K", help="charge and wall temperature")
    p.add_argument("--amplitude", default="25 mm", help="travel of the loops figure")
    p.add_argument("--output", required=True)
    p.set_defaults(run=cmd_gas_spring)
