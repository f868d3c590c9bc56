"""``hydrogas test-plan`` and ``hydrogas demo``: a frequency x amplitude plan, its tables, figures and report."""

from __future__ import annotations

from ..errors import HydrogasError, SolverError
from .common import check_output_dir, load_from_args, progress_bar, solver_from_args, solver_options, split_list, strict_option, unit_options


def plan_from_args(args):
    from ..testplan import TestPlan

    common = {"cycles": args.cycles}
    if args.speeds or args.wavelengths:
        if not (args.speeds and args.wavelengths):
            raise HydrogasError("--speeds and --wavelengths go together")
        if args.frequencies is not None:
            raise HydrogasError("give either --frequencies or --speeds with --wavelengths, not both")
        return TestPlan.from_roads(split_list(args.speeds), split_list(args.wavelengths), split_list(args.amplitudes), **common)
    frequencies = args.frequencies if args.frequencies is not None else "1,2,3,4,5"
    return TestPlan(split_list(frequencies), split_list(args.amplitudes), **common)


def run_plan(args) -> int:
    from ..report import figure_count, validity_notes, write_test_plan
    from ..testplan import run_test_plan

    from ..simulation import check_step_budget

    settings = solver_from_args(args)
    plan = plan_from_args(args)
    if not (isinstance(plan.cycles, int) and plan.cycles >= 1):
        raise HydrogasError(f"cycles: must be a whole number of at least 1, got {plan.cycles}")
    unit = load_from_args(args)
    for _, sine in plan.points():
        unit._core.check_sine(sine.frequency, sine.amplitude)
    check_step_budget(unit, max((s for _, s in plan.points()), key=lambda s: s.peak_velocity), plan.cycles, settings)
    out = check_output_dir(args.output)
    n_points = len(plan.frequencies) * len(plan.amplitudes)
    n_figures = figure_count(plan)
    with progress_bar(n_points + n_figures, "test plan") as bar:
        state = {"done": 0}

        def simulated(done, total):
            bar.update(done - state["done"])
            state["done"] = done

        result = run_test_plan(unit, plan, solver=settings, progress=simulated)
        written = write_test_plan(result, out, progress=lambda stem: bar.update(1))
    s = result.summary
    print(f"{unit.name} unit: {len(s)} points, {len(plan.amplitudes)} amplitudes x {len(plan.frequencies)} frequencies, {plan.cycles} cycles each")
    print(f"  solver {settings.describe()}")
    print(f"  peak damping force: rebound up to {s['peak_damping_force_rebound'].max() / 1e3:.2f} kN, "
          f"compression down to {s['peak_damping_force_compression'].min() / 1e3:.2f} kN")
    print(f"wrote {len(written)} files to {out}: summary.csv, cycles.csv, report.html and the figures")
    notes = validity_notes(result)
    if notes:
        print(f"{len(notes)} of {len(s)} points are outside the model's validity (marked in summary.csv and the report):")
        for n in notes:
            print("  " + n)
    else:
        print("every point is inside the model's validity")
    if result.failures and not result.results:
        sine, error = result.failures[0]
        raise SolverError(f"the solve failed at every point of the plan (the first, {sine.label()}: {error})")
    return 0


def cmd_test_plan(args) -> int:
    return run_plan(args)


def cmd_demo(args) -> int:
    """The main job: the paper's full plan on the unit, with its report."""
    args.frequencies, args.amplitudes, args.speeds, args.wavelengths, args.cycles = None, "10,20,30,40,50mm", None, None, 5
    return run_plan(args)


def register(sub) -> None:
    p = sub.add_parser("test-plan", help="run a frequency x amplitude plan and write its tables, figures and report")
    unit_options(p)
    p.add_argument("--frequencies", help="comma-separated, Hz (default the paper's 1,2,3,4,5)")
    p.add_argument("--amplitudes", default="10,20,30,40,50mm", help="comma-separated; a unit on the last applies to all (default 10,20,30,40,50mm)")
    p.add_argument("--speeds", help="road speeds, e.g. 5,10,20km/h (with --wavelengths: f = v / a; default: none, --frequencies)")
    p.add_argument("--wavelengths", help="road wavelengths, e.g. 2,4m (with --speeds; default: none)")
    p.add_argument("--cycles", type=int, default=5, help="periods each point runs (default 5); the last is read off")
    solver_options(p)
    strict_option(p)
    p.add_argument("--output", required=True, help="folder to write into (made if missing; required)")
    p.set_defaults(run=cmd_test_plan)


    p = sub.add_parser("demo", help="the main job: the paper's plan on the BMR unit, with its report")
    unit_options(p)
    solver_options(p)
    strict_option(p)
    p.add_argument("--output", default="out", help="folder for the tables, figures and report (default out)")
    p.set_defaults(run=cmd_demo)
