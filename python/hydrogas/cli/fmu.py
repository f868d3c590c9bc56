"""``hydrogas fmu``: the unit as a co-simulation FMU (FMI 3.0 or 2.0)."""

from __future__ import annotations

from ..errors import HydrogasError
from .common import check_output_file, load_from_args, unit_options


def cmd_fmu(args) -> int:
    from ..fmu import export_fmu, library_path

    if not args.output.endswith(".fmu"):
        raise HydrogasError(f"--output '{args.output}': an FMU's file name ends in .fmu")
    out = check_output_file(args.output)
    unit = load_from_args(args)
    library_path()  # fails with one line, before any work, where the library is not built
    path = export_fmu(unit, out, fmi_version=args.fmi)
    print(f"wrote {path}: FMI {args.fmi}.0 co-simulation FMU of the {unit.name} unit (model {unit.model}, gas {unit.gas}); "
          f"inputs displacement, velocity; outputs force, damping_force, p1, p2, p_gas, x_float, gas_temperature, valid")
    return 0


def register(sub) -> None:
    p = sub.add_parser("fmu", help="export the unit as a co-simulation FMU (FMI 3.0 or 2.0) for Simulink, Dymola, OpenModelica, FMPy ...")
    unit_options(p)
    p.add_argument("--fmi", type=int, choices=(3, 2), default=3, help="FMI version (default 3)")
    p.add_argument("--output", required=True, help="the FMU file to write, ending in .fmu (required)")
    p.set_defaults(run=cmd_fmu)
