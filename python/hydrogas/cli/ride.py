"""``hydrogas ride`` and ``hydrogas ride-limit``: a vehicle over a road, and the
ride-limited speed over ISO 8608 classes (docs/vehicle.md)."""

from __future__ import annotations

import re
import sys

import numpy as np

from ..errors import HydrogasError
from .common import check_output_dir, overrides, progress_bar, split_list, strict_option


def _vehicle_options(p) -> None:
    p.add_argument("--vehicle", default="bmr-pitch", help="built-in vehicle (bmr-quarter, bmr-pitch) or a vehicle file (TOML)")
    p.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help='override a vehicle value by its path, e.g. "hull.mass=20 t", "station[*].tyre_stiffness=1.1 MN/m" '
                        "(repeatable; default: none, the vehicle as its file says)")
    p.add_argument("--suspension", choices=("unit", "torsion-bar"), default=None,
                   help="the units, or torsion bars and linear dampers in their place (default: as the vehicle file says)")
    p.add_argument("--seed", type=int, default=None, help="the ISO 8608 road's seed (default 0)")
    g = p.add_argument_group("solver")
    g.add_argument("--rtol", type=float, default=None, help="relative tolerance of the solver (default: the core's ride default, docs/vehicle.md section 8)")
    g.add_argument("--atol", type=float, default=None,
                   help="absolute tolerance, relative to each state's size (default: the core's ride default)")
    g.add_argument("--method", default=None,
                   help="the integrator: rodas4, rodas4p or rodas3 (rodas3 is the cheaper on vehicles of several stations; default: rodas4, the core's ride default, docs/vehicle.md section 8)")
    g.add_argument("--step-budget", type=int, default=None, help="most solver steps a run may take (default: the core's)")
    p.add_argument("--sample-rate", default="200 Hz", help="samples a second of the series")
    p.add_argument("--settle", default="0 s", help="time at the start that the measures leave out")
    strict_option(p)


def _solver(args) -> dict:
    """The solver settings given on the command line (the rest: the core's ride defaults)."""
    from ..simulation import SolverSettings

    fields = {}
    for name in ("method", "rtol", "atol", "step_budget"):
        if getattr(args, name) is not None:
            fields[name] = getattr(args, name)
    SolverSettings(**fields)  # checked before any work
    return fields


def _common(args):
    from ..quantities import to_si
    from ..ride import load_vehicle

    solver = _solver(args)
    rate = to_si(args.sample_rate, "Hz", "--sample-rate")
    if not rate > 0:
        raise HydrogasError(f"--sample-rate: must be positive, got {args.sample_rate!r}")
    settle = to_si(args.settle, "s", "--settle")
    if settle < 0:
        raise HydrogasError(f"--settle: must not be negative, got {args.settle!r}")
    vehicle = load_vehicle(args.vehicle, overrides=overrides(args.set), suspension=args.suspension)
    return vehicle, solver, rate, settle


def cmd_ride(args) -> int:
    from ..ride.report import figure_columns, write_ride
    from ..ride.result import select_columns
    from ..ride.road import ISO8608
    from ..ride.run import Job, ride

    vehicle, solver, rate, settle = _common(args)
    job = Job(vehicle, args.road, args.speed, args.distance, args.seed, rate, settle=settle)
    if args.seed is not None and not isinstance(job.road, ISO8608):
        print(f"hydrogas: warning: --seed: {job.road.label()} is not random; the seed changes nothing", file=sys.stderr)
    if args.columns is not None and not args.columns.strip():
        raise HydrogasError("--columns: empty; name the series to keep (leave the option out to keep every one)")
    # --columns: what series.parquet keeps; the core records those and what the figures and measures read.
    series = select_columns(args.columns, vehicle.n_stations) if args.columns is not None else None
    keep = None if series is None else series + figure_columns(vehicle.n_stations)
    job.check()
    if args.compare and vehicle.suspension != "unit":
        raise HydrogasError(f"--compare: the vehicle already rides on {vehicle.suspension}s; it compares a vehicle on units with its torsion-bar twin")
    bar_vehicle = vehicle.with_suspension("torsion-bar").check() if args.compare else None
    out = check_output_dir(args.output)
    n_figures = 4
    with progress_bar(1 + (bar_vehicle is not None) + n_figures, "ride") as bar:
        result = ride(job.vehicle, job.road, job.speed, job.distance, solver=solver, sample_rate=rate, settle=settle, columns=keep)
        bar.update(1)
        twin = None
        if bar_vehicle is not None:
            twin = ride(bar_vehicle, job.road, job.speed, job.distance, solver=solver, sample_rate=rate, settle=settle, columns=keep)
            bar.update(1)
        written = write_ride(result, out, twin, progress=lambda stem: bar.update(1), series=series)
    for r in [result] + ([twin] if twin is not None else []):
        head, *rest = r.describe()
        print(f"{head}:")
        for line in rest:
            print(f"  {line}")
    print(f"wrote {len(written)} files to {out}: series.parquet, summary.csv, report.html and the figures")
    return 0


def parse_speeds(text: str, points: int = 12) -> list[str]:
    """``"5..60km/h"`` -> 12 speeds from 5 to 60 km/h; ``"10,20,30km/h"`` -> those."""
    m = re.match(r"^\s*([0-9.eE+-]+)\s*([^.\s][^.]*?)?\s*\.\.\s*([0-9.eE+-]+)\s*(.*)$", text)
    if m:
        lo, hi = float(m.group(1)), float(m.group(3))
        first, unit = (m.group(2) or "").strip(), m.group(4).strip() or "m/s"
        if first and first != unit:  # "10mph..20mph" names the unit twice; "10mph..20km/h" is two units
            if m.group(4).strip():
                raise HydrogasError(f"--speeds {text!r}: the range's ends in two units ({first}, {unit}); give one")
            unit = first
        if not hi > lo:
            raise HydrogasError(f"--speeds {text!r}: the range must rise (from {lo:g} to {hi:g})")
        return [f"{v:.10g} {unit}" for v in np.linspace(lo, hi, points)]
    return split_list(text)


def cmd_ride_limit(args) -> int:
    from ..ride.absorbed_power import weighting
    from ..ride.limit import ride_limit
    from ..ride.report import write_ride_limit
    from ..ride.road import ISO8608
    from ..ride.run import Job, distance_si, speed_si

    vehicle, solver, rate, settle = _common(args)
    classes = [c.strip() for c in args.classes.split(",")]
    if not all(classes):
        raise HydrogasError(f"--classes {args.classes!r}: an empty item in the list")
    if len({c.upper() for c in classes}) != len(classes):
        raise HydrogasError(f"--classes {args.classes!r}: a class is given twice")
    if not (isinstance(args.points, int) and args.points >= 2):
        raise HydrogasError(f"--points: must be at least 2, got {args.points}")
    speeds = sorted(speed_si(s) for s in parse_speeds(args.speeds, args.points))
    d = distance_si(args.distance)
    for c in classes:
        ISO8608(c)  # an unknown class fails here, before any work
    body = weighting(args.absorbed_power)
    Job(vehicle, ISO8608(classes[0]), speeds[-1], d, args.seed, rate, settle=settle).check()  # the shortest run
    out = check_output_dir(args.output)
    rides = len(classes) * len(speeds)
    with progress_bar(rides + 1, "ride-limit") as bar:
        limit = ride_limit(vehicle, classes, speeds, d, seed=args.seed or 0, solver=solver, sample_rate=rate,
                           settle=settle, progress=lambda done, total: bar.update(1), body=body)
        written = write_ride_limit(limit, out, progress=lambda what: bar.update(1))
    print(f"{vehicle.name} ({vehicle.suspension}): absorbed power at {len(speeds)} speeds on {len(classes)} ISO 8608 classes, {d:.4g} m each")
    for _, r in limit.limits.iterrows():
        if np.isfinite(r["limit_speed"]):
            print(f"  class {r['road_class']}: {limit.limit_w:g} W ({limit.weighting} weighting) at {r['limit_speed'] * 3.6:.3g} km/h")
        else:
            print(f"  class {r['road_class']}: {r['note']} ({limit.weighting} weighting)")
    bad = limit.table[~limit.table["valid"].astype(bool)]
    if len(bad):
        print(f"  {len(bad)} of {len(limit.table)} runs left the model's validity (marked in ride_limit.csv)")
    print(f"wrote {len(written)} files to {out}: ride_limit.csv, limit_speeds.csv, report.html and the figure")
    return 0


def register(sub) -> None:
    p = sub.add_parser("ride", help="drive a vehicle over a road: series, ride measures, figures and report")
    _vehicle_options(p)
    p.add_argument("--road", required=True, help="required: iso8608:D, sine:20mm:4m, bump:0.1m:0.5m[:START], pothole:..., step:50mm, ramp:0.1m:2m, profile:FILE.csv")
    p.add_argument("--speed", required=True, help="required: the speed, e.g. 30km/h")
    p.add_argument("--distance", required=True, help="required: the road length, e.g. 1km")
    p.add_argument("--compare", action="store_true", help="also run the torsion-bar twin and report both (default: off)")
    p.add_argument("--columns", default=None, metavar="SERIES,...",
                   help="the series series.parquet keeps, comma-separated (hydrogas.columns' ride series: seat_acc, "
                        "wheel_travel for every station, wheel_travel_2 for one; time always); the run records only those "
                        "and what the figures and measures read (default: every series)")
    p.add_argument("--output", required=True, help="required: the folder to write into (made if missing)")
    p.set_defaults(run=cmd_ride)

    p = sub.add_parser("ride-limit", help="absorbed power against speed on ISO 8608 classes: the ride-limited speed")
    _vehicle_options(p)
    p.add_argument("--classes", default="C,D,E,F", help="ISO 8608 classes, comma-separated")
    p.add_argument("--speeds", default="5..60km/h", help="a range (from..to with a unit: --points speeds) or a list (10,20,30km/h)")
    p.add_argument("--points", type=int, default=12, help="speeds in a range")
    p.add_argument("--distance", default="1km", help="road length a run")
    p.add_argument("--absorbed-power", default="body", choices=["body", "chrono"],
                   help="the absorbed-power weighting the 6 W limit is read on: the seated-body model or "
                        "Project Chrono's vertical filter (docs/vehicle.md section 6.3)")
    p.add_argument("--output", required=True, help="required: the folder to write into (made if missing)")
    p.set_defaults(run=cmd_ride_limit)
