"""Benchmark of `hydrogas ride-limit` (README figures): 4 ISO 8608 classes x 12 speeds
x 1 km on the pitch-plane vehicle (bmr-pitch, six stations on BMR units) as one
`ride_batch` across the cores, against the issue's budget of 30 s on a 2-core machine.
Also one pitch-plane ride and one quarter-vehicle ride (ISO class D, 1 km at 30 km/h)
on one core, the same through the Python API as a user calls it.

Use the normal release profile (`make build`), not the quick non-LTO one.

    python benchmarks/ride_limit.py [--repeat N] [--output DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from machine import cpu_model  # benchmarks/machine.py: this folder is the script's first import path

import hydrogas as hg

ROOT = Path(__file__).resolve().parents[1]


def machine() -> dict:
    cpu = cpu_model()
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "hydrogas": hg.__version__}


def best(fn, repeat: int) -> tuple[float, object]:
    """Best wall-clock time of ``repeat`` calls (and the CPU time of that call, every thread's, in CPU)."""
    times, out = [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append((time.perf_counter() - t0, time.process_time() - c0))
    wall, cpu = min(times)
    CPU.append(cpu)
    return wall, out


CPU: list[float] = []


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--output", help="also write the ride-limit's tables, figure and report there")
    args = ap.parse_args()
    pitch = hg.load_vehicle("bmr-pitch").check()
    quarter = hg.load_vehicle("bmr-quarter").check()
    road = hg.road.ISO8608("D", seed=1)
    results = {"machine": machine(), "load_average_at_start": os.getloadavg()[0]}

    t, res = best(lambda: hg.ride(quarter, road, "30 km/h", "1 km"), args.repeat)
    results["quarter_1km_30kmh_s"] = t
    results["quarter_1km_30kmh_cpu_s"] = CPU[-1]
    results["quarter_real_time_factor"] = 120.0 / t
    print(f"quarter vehicle, class D, 1 km at 30 km/h (120 s of ride): {t:.3f} s ({120 / t:.0f}x real time), CPU {CPU[-1]:.2f} s")
    t, res = best(lambda: hg.ride(pitch, road, "30 km/h", "1 km"), args.repeat)
    results["pitch_1km_30kmh_s"] = t
    results["pitch_1km_30kmh_cpu_s"] = CPU[-1]
    print(f"pitch-plane vehicle (6 stations), same road: {t:.3f} s ({120 / t:.0f}x real time), CPU {CPU[-1]:.2f} s")
    speeds = list(range(5, 65, 5))
    t, limit = best(lambda: hg.ride_limit(pitch, ["C", "D", "E", "F"], [f"{v} km/h" for v in speeds], "1 km"),
                    max(1, args.repeat - 1))
    results["ride_limit_4x12x1km_s"] = t
    results["ride_limit_4x12x1km_cpu_s"] = CPU[-1]
    simulated = float(sum(1000.0 / (v / 3.6) for v in speeds)) * 4
    results["ride_limit_simulated_s"] = simulated
    print(f"ride-limit, 4 classes x 12 speeds x 1 km on bmr-pitch ({simulated:.0f} s of ride) on {os.cpu_count()} cores: "
          f"{t:.2f} s wall, {CPU[-1]:.1f} s CPU (budget 30 s wall)")
    for _, r in limit.limits.iterrows():
        where = f"at {r['limit_speed'] * 3.6:.3g} km/h" if r["limit_speed"] == r["limit_speed"] else f"not reached: {r['note']}"
        print(f"  class {r['road_class']}: 6 W {where}")
    # None where 6 W is not reached (the note says why), so that the file is strict JSON
    results["limit_speeds_km_h"] = {r["road_class"]: (r["limit_speed"] * 3.6 if r["limit_speed"] == r["limit_speed"] else None)
                                    for _, r in limit.limits.iterrows()}
    results["limit_notes"] = {r["road_class"]: r["note"] for _, r in limit.limits.iterrows()}
    if args.output:
        from hydrogas.ride.report import write_ride_limit

        Path(args.output).mkdir(parents=True, exist_ok=True)
        write_ride_limit(limit, args.output)
    (ROOT / "benchmarks" / "ride_limit.json").write_text(json.dumps(results, indent=2) + "\n")
    print("wrote benchmarks/ride_limit.json")


if __name__ == "__main__":
    main()
