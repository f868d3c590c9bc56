"""Benchmark of the vehicle core (README, vehicle section, figures).

- Quarter vehicle on the BMR unit (paper model), ISO 8608 class D, 1 km at
  30 km/h (120 s), sampled at 200 Hz: the core at its default tolerances,
  its accuracy against a tight run of itself (rtol 1e-8), and the same
  quarter vehicle in SciPy's solve_ivp (tests/reference/scipy_vehicle.py,
  LSODA with the analytic Jacobian; BDF and Radau on the first 10 s) at
  tolerances that bracket the core's accuracy, over the same road.
- Pitch-plane vehicle with 6 stations (BMR units, 5 m between the end
  stations), the same road and run.
- The cost of a step for 2, 4, 8 and 16 stations (10 s of the same road).

Times are the process's CPU time (time.process_time), best of 3 for the core:
on a shared machine the wall clock measures the other jobs too.
Writes benchmarks/vehicle_results.json.

    python benchmarks/vehicle.py [--quick]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from machine import cpu_model  # benchmarks/machine.py: this folder is the script's first import path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from hydrogas import _core  # noqa: E402
from reference import scipy_vehicle  # noqa: E402
from reference.scipy_model import BMR  # noqa: E402

SPEED = 30 / 3.6
RATE = 200.0


def cpu() -> str:
    return cpu_model()


def station(i: int, x: float) -> dict:
    veh = scipy_vehicle.quarter_vehicle()
    stop = {"travel": veh["stop_travel"], "stiffness": veh["stop_stiffness"], "damping": veh["stop_damping"]}
    return {"name": f"s{i}", "x": x, "suspension": {"kind": "unit", "values": dict(BMR), "model": "paper", "gas": "polytropic"},
            "mounting": {"kind": "direct"}, "wheel_mass": veh["wheel_mass"], "tyre_stiffness": veh["tyre_stiffness"],
            "tyre_damping": veh["tyre_damping"], "bump_stop": stop, "rebound_stop": stop}


def vehicle(n: int) -> dict:
    """The quarter vehicle (n = 1) or n stations along 5 m, each unit carrying its mid-stroke load."""
    hull = scipy_vehicle.quarter_vehicle()["hull_mass"]
    if n == 1:
        return {"name": "quarter", "hull": {"mass": hull}, "stations": [station(0, 0.0)]}
    xs = np.linspace(2.5, -2.5, n)
    mass = hull * n
    return {"name": f"pitch-{n}", "hull": {"mass": mass, "pitch_inertia": mass * 1.6**2, "seat_x": 1.5},
            "stations": [station(i, float(x)) for i, x in enumerate(xs)]}


def timed(f, repeat=3):
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.process_time()
        out = f()
        best = min(best, time.process_time() - t)
    return best, out


def errors(a, b, skip):
    """Largest and r.m.s. difference after `skip` samples, each over b's r.m.s."""
    d = a[skip:] - b[skip:]
    scale = np.std(b[skip:])
    return float(np.max(np.abs(d)) / scale), float(np.sqrt(np.mean(d * d)) / scale)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="20 s rides instead of 120 s (a smoke run)")
    args = ap.parse_args()
    duration = 20.0 if args.quick else 120.0
    road = {"kind": "iso8608", "class": "D", "seed": 1, "length": SPEED * duration + 10.0}
    times = np.arange(0.0, duration + 1e-9, 1 / RATE)
    skip = int(2 * RATE)
    results = {"cpu": cpu(), "duration_s": duration, "speed_m_s": SPEED, "road": road}

    quarter = _core.CoreVehicle(vehicle(1))
    ref = _core.ride(quarter, road, SPEED, times, rtol=1e-8, atol=1e-10)
    seconds, run = timed(lambda: _core.ride(quarter, road, SPEED, times))
    err_max, err_rms = errors(run["hull_heave_acc"], ref["hull_heave_acc"], skip)
    results["quarter_core"] = {"cpu_s": seconds, "steps": run["meta"]["stats"]["accepted_steps"] + run["meta"]["stats"]["rejected_steps"],
                               "error_max": err_max, "error_rms": err_rms, "real_time_factor": duration / seconds}
    print(f"core quarter vehicle: {seconds:.3f} s CPU for {duration:.0f} s ({duration / seconds:.0f}x real time), "
          f"hull acceleration error max {err_max:.2e} rms {err_rms:.2e} of its r.m.s.", flush=True)

    # SciPy over the same road, sampled finely and splined the same way.
    d = np.arange(0.0, road["length"], 0.005)
    h = _core.road_profile(road, d)["h"]
    veh = scipy_vehicle.quarter_vehicle()
    scipy_runs = []
    for method, rtol, span in [("LSODA", 1e-5, duration), ("LSODA", 1e-6, duration), ("BDF", 1e-6, 10.0), ("Radau", 1e-6, 10.0)]:
        t_run = times[times <= span + 1e-9]
        out = scipy_vehicle.ride(veh, d, h, SPEED, t_run, rtol=rtol, method=method)
        e_max, e_rms = errors(out["hull_heave_acc"], ref["hull_heave_acc"][: len(t_run)], skip)
        # Per second of ride, for the runs over the first 10 s.
        scipy_runs.append({"method": method, "rtol": rtol, "span_s": span, "cpu_s": out["seconds"], "nfev": int(out["nfev"]),
                           "error_max": e_max, "error_rms": e_rms})
        print(f"SciPy {method} rtol {rtol:g} over {span:.0f} s: {out['seconds']:.2f} s CPU, error max {e_max:.2e} rms {e_rms:.2e}", flush=True)
    results["quarter_scipy"] = scipy_runs
    # Equal accuracy: the loosest full-length LSODA run at least as accurate as the core (largest error).
    full = [r for r in scipy_runs if r["span_s"] == duration and r["error_max"] <= err_max]
    match = min(full, key=lambda r: r["cpu_s"]) if full else max((r for r in scipy_runs if r["span_s"] == duration), key=lambda r: r["cpu_s"])
    results["speedup_vs_scipy"] = {"method": match["method"], "rtol": match["rtol"], "ratio": match["cpu_s"] / seconds,
                                   "scipy_at_least_as_accurate": match["error_max"] <= err_max}
    for r in scipy_runs:
        if r["span_s"] < duration:
            r["ratio_per_ride_second"] = (r["cpu_s"] / r["span_s"]) / (seconds / duration)
    print(f"core vs SciPy {match['method']} at rtol {match['rtol']:g}: {match['cpu_s'] / seconds:.0f}x", flush=True)

    pitch = _core.CoreVehicle(vehicle(6))
    seconds6, run6 = timed(lambda: _core.ride(pitch, road, SPEED, times))
    st6 = run6["meta"]["stats"]
    results["pitch6_core"] = {"cpu_s": seconds6, "steps": st6["accepted_steps"] + st6["rejected_steps"]}
    print(f"core pitch plane, 6 stations: {seconds6:.3f} s CPU ({st6['accepted_steps'] + st6['rejected_steps']} steps)", flush=True)

    short = times[times <= 10.0 + 1e-9]
    costs = []
    for n in (2, 4, 8, 16):
        v = _core.CoreVehicle(vehicle(n))
        s, r = timed(lambda: _core.ride(v, road, SPEED, short))
        steps = r["meta"]["stats"]["accepted_steps"] + r["meta"]["stats"]["rejected_steps"]
        costs.append({"stations": n, "cpu_s": s, "steps": steps, "us_per_step": s / steps * 1e6, "us_per_step_station": s / steps * 1e6 / n})
        print(f"{n:2d} stations: {s / steps * 1e6:6.2f} us a step, {s / steps * 1e6 / n:5.2f} us a step a station", flush=True)
    per = [c["us_per_step_station"] for c in costs]
    results["step_cost"] = costs
    results["step_cost_spread"] = max(per) / min(per)
    print(f"cost of a step a station: spread {max(per) / min(per):.2f}x over 2-16 stations")
    out = ROOT / "benchmarks" / "vehicle_results.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
