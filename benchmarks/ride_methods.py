"""Work against precision of the ride integrators (docs/vehicle.md section 8.1).

Runs the core's `examples/ride_methods` (bmr-quarter and bmr-pitch, ISO 8608 class D, seed 1,
1 km at 30 km/h: 120 s, 200 Hz samples) for RODAS4, the rides' default, and the implicit
ESDIRK4 and ESDIRK3 (crates/hydrogas-core/src/solver/esdirk.rs) at several `rtol`; each run's
error is the largest and the r.m.s. difference of its hull acceleration from a RODAS4 run at
`rtol` 1e-8, over that signal's r.m.s. (after the first 2 s). At equal accuracy: each implicit
method's CPU time interpolated (log-log, between its two runs that bracket the error) at the
error of each RODAS4 run, and the ratio of the two times.

CPU time of the thread, best of 5 (the machine is shared: a best of 3 still wandered by 70 %). Writes benchmarks/ride_methods.json.
`--methods` names others to run against RODAS4 (the 4-stage Rosenbrock methods RODAS3, ROS34PW2,
ROS3PRL2 too), `--reference` the reference's `rtol`.

    python benchmarks/ride_methods.py [--quick] [--methods ESDIRK4,ESDIRK3] [--reference 1e-8]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
from pathlib import Path

from machine import cpu_model  # benchmarks/machine.py: this folder is the script's first import path

ROOT = Path(__file__).resolve().parents[1]
RTOLS = "1e-3,3e-4,1e-4,3e-5,1e-5,3e-6,1e-6"


def runs(method: str, seconds: float, repeat: int, reference: float = 1e-8) -> list[dict]:
    cmd = ["cargo", "run", "--release", "-q", "-p", "hydrogas-core", "--example", "ride_methods", "--",
           "q,p", str(seconds), str(repeat), RTOLS, "0.05", "0.05", "1", "0.5", "6", method, str(reference)]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def time_at(points: list[dict], error: float, key: str) -> float | None:
    """CPU time at `error`: log-log between the two runs that bracket it, else None."""
    pts = sorted((p[key], p["cpu_s"]) for p in points)
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= error <= e1 and e1 > e0:
            u = math.log(error / e0) / math.log(e1 / e0)
            return math.exp(math.log(t0) + u * (math.log(t1) - math.log(t0)))
    return None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="20 s rides, one run each (a smoke run)")
    ap.add_argument("--methods", default="ESDIRK4,ESDIRK3", help="the methods run against RODAS4 (default: ESDIRK4,ESDIRK3)")
    ap.add_argument("--reference", type=float, default=1e-8, help="the reference run's rtol (default: 1e-8)")
    args = ap.parse_args()
    methods = args.methods.split(",")
    seconds, repeat = (20.0, 1) if args.quick else (120.0, 5)
    load = os.getloadavg()[0]
    all_runs = runs(args.methods, seconds, repeat, args.reference)
    results = {"cpu": cpu_model(), "load_average_at_start": load, "load_average_at_end": os.getloadavg()[0],
               "ride_s": seconds, "reference_rtol": args.reference, "runs": all_runs, "equal_accuracy": []}
    for vehicle in sorted({r["vehicle"] for r in all_runs}):
        rodas = [r for r in all_runs if r["vehicle"] == vehicle and r["method"] == "RODAS4"]
        for method in (m.upper() for m in methods):
            other = [r for r in all_runs if r["vehicle"] == vehicle and r["method"] == method]
            for key in ("hull_acc_err_max", "hull_acc_err_rms"):
                for r in rodas:
                    t = time_at(other, r[key], key)
                    if t is not None:
                        row = {"vehicle": vehicle, "method": method, "error": key, "rodas4_rtol": r["rtol"], "value": r[key],
                               "rodas4_cpu_s": r["cpu_s"], "cpu_s": t, "ratio": t / r["cpu_s"]}
                        results["equal_accuracy"].append(row)
                        print(f"{vehicle} {method} at RODAS4's {key} {r[key]:.2e} (rtol {r['rtol']:g}): "
                              f"{t:.3f} s against {r['cpu_s']:.3f} s, {t / r['cpu_s']:.2f}x", flush=True)
    out = ROOT / "benchmarks" / "ride_methods.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
