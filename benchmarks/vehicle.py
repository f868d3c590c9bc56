"""Benchmark of the vehicle core (README, vehicle section, figures).

- Quarter vehicle `bmr-quarter` (the BMR unit, paper model, mounted directly; its numbers
  in tests/reference/scipy_vehicle.py's form), ISO 8608 class D, 1 km at 30 km/h (120 s),
  sampled at 200 Hz. Equal accuracy as a work-precision comparison: the core at ten
  `rtol` (1e-3 .. 3e-8) and SciPy's solve_ivp LSODA with the analytic Jacobian
  (tests/reference/scipy_vehicle.py) at nine (1e-4 .. 1e-8, half decades), each run's error the largest
  (and the r.m.s.) difference of its hull acceleration from a tight run of the core
  (`rtol` 1e-10), over the hull acceleration's r.m.s.; each solver's CPU time interpolated
  (log-log, between its two runs that bracket it) at the same error, and the ratio of the
  two times reported at the core's default error and at every error both solvers reach.
  The core's runs span LSODA's errors (down to its tightest), so that no error LSODA
  reaches is left out of the comparison; below `rtol` 1e-6 the core's `atol` follows its
  `rtol` (`min(1e-6, rtol)`: the default 1e-6 there would floor its error), at and above
  it is the rides' default. `work_precision_previous_range` repeats the comparison over
  the runs this benchmark made before (core 1e-3 .. 1e-5, LSODA 1e-4 .. 1e-7), from the
  same runs, for a before/after at one machine state.
  Equal work: each solver is timed for the same job, the four series SciPy's model forms (hull
  acceleration, wheel travel, unit force, tyre force) at the samples from the road's samples:
  SciPy's solve_ivp and its forming of the series; the core's ride asked for those columns, less
  its setup (a ride of one sample: the ISO road generated and the static state solved, neither of
  which SciPy's timed part does). `quarter_core` is the ride as a user runs it (every column,
  setup included), for the 0.3 s target.
  The reference checked against SciPy's Radau at `rtol` 1e-8 on the first 10 s, and
  against the core at `rtol` 1e-12 there (`reference_check`). (The reference was the core
  at `rtol` 1e-8 while the tightest runs stopped at 1e-5 and 1e-7: 1.2e-6 from Radau.)
  BDF and Radau at `rtol` 1e-6 on the first 10 s, per second of ride.
- Pitch-plane vehicle `bmr-pitch` (six trailing-arm stations), the same road and run.
- The cost of a step for 2, 4, 8 and 16 stations (direct mounting, 5 m between the end
  stations, 10 s of the same road): a step's cost a station and its spread (each run's CPU
  time less the same vehicle's ride of one sample, which builds the whole 1 km road and
  solves the static state: a step does neither; with it as well), and the marginal
  cost of a station, (cost(2n) - cost(n)) / n for 2->4, 4->8 and 8->16, and its spread (flat
  for linear growth whatever the fixed part of a step; cubic growth would quadruple it).

Times are the process's CPU time (time.process_time): on a shared machine the wall
clock measures the other jobs too. The host's own speed still moves (1.7x within
minutes on this virtual machine), so in the LSODA comparison each core run is the mean of
its repeats over 2 s (not a best of few, which catches the host's fast moments where a
long LSODA run averages over them), and around every timed run a probe (the core's
default ride, its mean over 1.5 s) measures the host's speed: the comparison's times are
each run's raw time scaled to the median probe (`cpu_s`; the raw one `cpu_s_raw`), so
that a ratio compares two runs in one state of the host. The other rows: best of 5.
Writes benchmarks/vehicle_results.json.

    python benchmarks/vehicle.py [--quick]
"""
from __future__ import annotations

import argparse
import json
import os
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
# bmr-quarter's station (python/hydrogas/data/vehicles/bmr-quarter.toml) in the SciPy model's terms.
QUARTER = {"wheel_mass": 250.0, "tyre_stiffness": 1.0e6, "tyre_damping": 1500.0}
CORE_RTOLS = [1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8]
# Half decades: LSODA's error falls steeply with its rtol (100 % largest error at 1e-4, 1.8 % at 1e-5), so
# whole decades left the interpolation at the core's errors spanning a factor of 57 in error.
LSODA_RTOLS = [1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8]
# The runs the comparison used before it spanned LSODA's errors (work_precision_previous_range).
PREVIOUS_CORE_RTOLS = [1e-3, 3e-4, 1e-4, 3e-5, 1e-5]
PREVIOUS_LSODA_RTOLS = [1e-4, 1e-5, 1e-6, 1e-7]
# What both solvers are timed for (equal work): the series SciPy's model forms (hull acceleration,
# wheel travel, unit force, tyre force), from the solution over the road, without each one's setup.
QUARTER_COLUMNS = ["hull_heave_acc", "wheel_travel_0", "unit_force_0", "tyre_force_0"]
# The rides' default atol (RIDE_ATOL); below it the core's atol follows its rtol.
RIDE_ATOL = 1e-6
# Best of 5 for the core's runs (a fraction of a second each): on a shared machine a best of 3 still wandered by 50 %.
CORE_REPEAT = 5


def cpu() -> str:
    return cpu_model()


def station(i: int, x: float) -> dict:
    veh = scipy_vehicle.quarter_vehicle(**QUARTER)
    stop = {"travel": veh["stop_travel"], "stiffness": veh["stop_stiffness"], "damping": veh["stop_damping"]}
    return {"name": f"s{i}", "x": x, "suspension": {"kind": "unit", "values": dict(BMR), "model": "paper", "gas": "polytropic"},
            "mounting": {"kind": "direct"}, "wheel_mass": veh["wheel_mass"], "tyre_stiffness": veh["tyre_stiffness"],
            "tyre_damping": veh["tyre_damping"], "bump_stop": stop, "rebound_stop": stop}


def vehicle(n: int) -> dict:
    """The quarter vehicle (n = 1) or n stations along 5 m, each unit carrying its mid-stroke load."""
    hull = scipy_vehicle.quarter_vehicle(**QUARTER)["hull_mass"]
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


def mean_time(f, span):
    """(mean CPU time of f, its last result) over repeats filling at least `span` seconds: an average
    over the host's moments, as a long run's single time is (a best of few catches its fast ones)."""
    n, t0 = 0, time.process_time()
    while True:
        out = f()
        n += 1
        elapsed = time.process_time() - t0
        if elapsed >= span:
            return elapsed / n, out


def errors(a, b, skip):
    """Largest and r.m.s. difference after `skip` samples, each over b's r.m.s."""
    d = a[skip:] - b[skip:]
    scale = np.std(b[skip:])
    return float(np.max(np.abs(d)) / scale), float(np.sqrt(np.mean(d * d)) / scale)


def time_at(runs, error, key="error_max"):
    """CPU time (s) of a solver at `error`: log-log between the two of its `runs` that bracket it, else None."""
    pts = sorted((r[key], r["cpu_s"]) for r in runs)
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= error <= e1 and e1 > e0:
            u = np.log(error / e0) / np.log(e1 / e0)
            return float(np.exp(np.log(t0) + u * (np.log(t1) - np.log(t0))))
    return None


def work_precision(core_runs, lsoda_runs, key):
    """SciPy's time over the core's at the errors both reach: the core's runs' errors and LSODA's."""
    out = []
    for e in sorted({r[key] for r in core_runs} | {r[key] for r in lsoda_runs}):
        tc, ts = time_at(core_runs, e, key), time_at(lsoda_runs, e, key)
        if tc is not None and ts is not None:
            out.append({"error": e, "core_cpu_s": tc, "lsoda_cpu_s": ts, "ratio": ts / tc})
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="20 s rides instead of 120 s (a smoke run)")
    args = ap.parse_args()
    duration = 20.0 if args.quick else 120.0
    road = {"kind": "iso8608", "class": "D", "seed": 1, "length": SPEED * duration + 10.0}
    times = np.arange(0.0, duration + 1e-9, 1 / RATE)
    skip = int(2 * RATE)
    results = {"cpu": cpu(), "duration_s": duration, "speed_m_s": SPEED, "road": road, "load_average_at_start": os.getloadavg()[0]}

    quarter = _core.CoreVehicle(vehicle(1))
    ref = _core.ride(quarter, road, SPEED, times, rtol=1e-10, atol=1e-12)
    core_runs = []
    # The core's setup (the ISO road generated, the static state solved: SciPy's timed part has neither;
    # it is handed the road's samples and its static state is closed-form): a ride of one sample.
    setup, _ = mean_time(lambda: _core.ride(quarter, road, SPEED, times[:1], columns=QUARTER_COLUMNS), 0.5)
    def probe():
        """The host's speed now (s a ride): the core's default ride of the four columns, its mean over 1.5 s."""
        return mean_time(lambda: _core.ride(quarter, road, SPEED, times, columns=QUARTER_COLUMNS), 1.5)[0]

    probes = []
    for rtol in CORE_RTOLS:
        atol = min(RIDE_ATOL, rtol)
        before = probe()
        seconds, run = mean_time(lambda: _core.ride(quarter, road, SPEED, times, rtol=rtol, atol=atol, columns=QUARTER_COLUMNS), 2.0)
        probes.append(0.5 * (before + probe()))
        e_max, e_rms = errors(run["hull_heave_acc"], ref["hull_heave_acc"], skip)
        st = run["meta"]["stats"]
        core_runs.append({"rtol": rtol, "atol": atol, "cpu_s": max(seconds - setup, 1e-9), "cpu_s_with_setup": seconds, "probe_s": probes[-1],
                          "steps": st["accepted_steps"] + st["rejected_steps"],
                          "rejected": st["rejected_steps"], "error_max": e_max, "error_rms": e_rms})
        print(f"core quarter vehicle rtol {rtol:g} atol {atol:g}: {seconds - setup:.3f} s CPU net of its setup of {setup * 1e3:.1f} ms "
              f"({st['accepted_steps'] + st['rejected_steps']} steps), hull acceleration error max {e_max:.2e} rms {e_rms:.2e} of its r.m.s.",
              flush=True)
    default = min(core_runs, key=lambda r: abs(np.log(r["rtol"] / 3e-4)))
    # The ride as a user runs it (every column, the setup included): the 0.3 s target.
    whole, _ = timed(lambda: _core.ride(quarter, road, SPEED, times, rtol=default["rtol"], atol=default["atol"]), CORE_REPEAT)
    results["quarter_core"] = dict(default, cpu_s=whole, real_time_factor=duration / whole, setup_cpu_s=setup)
    print(f"core quarter vehicle as a user runs it (every column, setup included): {whole:.3f} s CPU ({duration / whole:.0f}x real time)", flush=True)
    results["quarter_core_runs"] = core_runs

    # SciPy over the same road, sampled finely and splined the same way.
    d = np.arange(0.0, road["length"], 0.005)
    h = _core.road_profile(road, d)["h"]
    veh = scipy_vehicle.quarter_vehicle(**QUARTER)
    scipy_runs = []
    plan = [("LSODA", r, duration) for r in LSODA_RTOLS] + [("BDF", 1e-6, min(10.0, duration)), ("Radau", 1e-6, min(10.0, duration))]
    for method, rtol, span in plan:
        t_run = times[times <= span + 1e-9]
        before = probe()
        out = scipy_vehicle.ride(veh, d, h, SPEED, t_run, rtol=rtol, method=method)
        probes.append(0.5 * (before + probe()))
        e_max, e_rms = errors(out["hull_heave_acc"], ref["hull_heave_acc"][: len(t_run)], skip)
        seconds = out["seconds"] + out["output_seconds"]
        scipy_runs.append({"method": method, "rtol": rtol, "span_s": span, "cpu_s": seconds, "solve_cpu_s": out["seconds"], "probe_s": probes[-1],
                           "nfev": int(out["nfev"]), "error_max": e_max, "error_rms": e_rms})
        print(f"SciPy {method} rtol {rtol:g} over {span:.0f} s: {seconds:.2f} s CPU ({out['seconds']:.2f} s solve_ivp), "
              f"error max {e_max:.2e} rms {e_rms:.2e}", flush=True)
    # The host's speed moved 1.7x within minutes on this virtual machine (LSODA's run at rtol 1e-8 took 18 s in
    # one run and 31 s in the next): every time is also given in the host's median state, its raw time
    # scaled by the median probe over the probe taken around it (the core's default ride, before and
    # after each run), so that a ratio of two times compares them in one state.
    median = float(np.median(probes))
    for r in core_runs + scipy_runs:
        r["cpu_s_raw"] = r["cpu_s"]
        r["cpu_s"] = r["cpu_s_raw"] * median / r["probe_s"]
    results["probe_median_s"], results["probe_spread"] = median, max(probes) / min(probes)
    print(f"the host's speed over the run: probes {min(probes):.3f} to {max(probes):.3f} s ({max(probes) / min(probes):.2f}x), "
          f"times below in its median state", flush=True)
    results["quarter_scipy"] = scipy_runs
    # The reference against an independent solver: SciPy's Radau (its own model, tests/reference) tight, on the first 10 s.
    span = min(10.0, duration)
    t_check = times[times <= span + 1e-9]
    radau = scipy_vehicle.ride(veh, d, h, SPEED, t_check, rtol=1e-8, method="Radau")
    tighter = _core.ride(quarter, road, SPEED, t_check, rtol=1e-12, atol=1e-14)
    a_ref = ref["hull_heave_acc"][: len(t_check)]
    check = {"span_s": span, "radau_rtol": 1e-8, "radau_cpu_s": radau["seconds"]}
    for name, other in (("radau", radau["hull_heave_acc"]), ("core_rtol_1e-12", tighter["hull_heave_acc"])):
        e_max, e_rms = errors(other, a_ref, skip)
        check[f"{name}_error_max"], check[f"{name}_error_rms"] = e_max, e_rms
    results["reference_check"] = check
    print(f"reference (core rtol 1e-10) against Radau rtol 1e-8 over {span:.0f} s: max {check['radau_error_max']:.1e}, "
          f"rms {check['radau_error_rms']:.1e}; against the core at rtol 1e-12: max {check['core_rtol_1e-12_error_max']:.1e}", flush=True)
    lsoda = [r for r in scipy_runs if r["method"] == "LSODA"]
    for r in scipy_runs:
        if r["span_s"] < duration:
            r["ratio_per_ride_second"] = (r["cpu_s"] / r["span_s"]) / (default["cpu_s"] / duration)  # default: net, 4 columns
    # Equal accuracy: each solver's time interpolated at the same error (largest sample error; r.m.s. error).
    wp = {key: work_precision(core_runs, lsoda, key) for key in ("error_max", "error_rms")}
    results["work_precision"] = wp
    previous = ([r for r in core_runs if r["rtol"] in PREVIOUS_CORE_RTOLS], [r for r in lsoda if r["rtol"] in PREVIOUS_LSODA_RTOLS])
    results["work_precision_previous_range"] = {key: work_precision(*previous, key) for key in ("error_max", "error_rms")}
    at_default = time_at(lsoda, default["error_max"])
    results["speedup_vs_lsoda_at_core_default_error"] = None if at_default is None else at_default / default["cpu_s"]
    for key, rows in wp.items():
        for row in rows:
            print(f"equal accuracy ({key} {row['error']:.2e}): core {row['core_cpu_s']:.3f} s, LSODA {row['lsoda_cpu_s']:.2f} s: "
                  f"{row['ratio']:.0f}x", flush=True)
    for key, name in (("error_max", "speedup_vs_lsoda"), ("error_rms", "speedup_vs_lsoda_rms")):
        for rows, suffix in ((wp[key], ""), (results["work_precision_previous_range"][key], "_previous_range")):
            if rows:
                ratios = [row["ratio"] for row in rows]
                results[name + suffix] = {"min": min(ratios), "max": max(ratios)}
                print(f"core vs LSODA at equal {key}{suffix.replace('_', ' ')}: {min(ratios):.0f}x to {max(ratios):.0f}x", flush=True)

    import hydrogas as hg
    pitch = hg.load_vehicle("bmr-pitch").check().core
    seconds6, run6 = timed(lambda: _core.ride(pitch, road, SPEED, times), CORE_REPEAT)
    st6 = run6["meta"]["stats"]
    results["pitch6_core"] = {"vehicle": "bmr-pitch", "cpu_s": seconds6, "steps": st6["accepted_steps"] + st6["rejected_steps"],
                              "rejected": st6["rejected_steps"], "us_per_step": seconds6 / (st6["accepted_steps"] + st6["rejected_steps"]) * 1e6}
    print(f"core bmr-pitch, 6 trailing-arm stations: {seconds6:.3f} s CPU ({st6['accepted_steps'] + st6['rejected_steps']} steps, "
          f"{st6['rejected_steps']} rejected)", flush=True)

    short = times[times <= 10.0 + 1e-9]
    costs = []
    for n in (2, 4, 8, 16):
        v = _core.CoreVehicle(vehicle(n))
        s, r = timed(lambda: _core.ride(v, road, SPEED, short), CORE_REPEAT)
        # A step's cost leaves out what the ride pays once before its first step (the 1 km road
        # built for a 10 s run, the static solve): the same vehicle's ride of one sample.
        setup, _ = timed(lambda: _core.ride(v, road, SPEED, times[:1]), CORE_REPEAT)
        steps = r["meta"]["stats"]["accepted_steps"] + r["meta"]["stats"]["rejected_steps"]
        net = max(s - setup, 0.0) / steps * 1e6
        costs.append({"stations": n, "cpu_s": s, "setup_cpu_s": setup, "steps": steps,
                      "us_per_step": net, "us_per_step_station": net / n,
                      "us_per_step_with_setup": s / steps * 1e6, "us_per_step_station_with_setup": s / steps * 1e6 / n})
        print(f"{n:2d} stations: {net:6.2f} us a step ({s / steps * 1e6:6.2f} with the ride's setup of {setup * 1e3:.2f} ms), "
              f"{net / n:5.2f} us a step a station", flush=True)
    # What a ride costs before its first step (the road built, 1 km of ISO 8608: 65,536 knots;
    # the run set up; the result handed over): the 2-station vehicle's ride of one sample.
    results["ride_fixed_cpu_s"] = costs[0]["setup_cpu_s"]
    per = [c["us_per_step_station"] for c in costs]
    gross = [c["us_per_step_station_with_setup"] for c in costs]
    results["step_cost"] = costs
    results["step_cost_spread"] = max(per) / min(per)
    results["step_cost_spread_with_setup"] = max(gross) / min(gross)
    print(f"cost of a step a station: spread {max(per) / min(per):.2f}x over 2-16 stations "
          f"({max(gross) / min(gross):.2f}x with each ride's setup spread over its steps)")
    # The marginal cost of a station, (cost(2n) - cost(n)) / n: what each doubling adds a station,
    # free of the fixed part of a step; linear growth keeps it flat (cubic growth would quadruple it).
    marginal = [{"stations_from": a["stations"], "stations_to": b["stations"], "us_per_step_station": (b["us_per_step"] - a["us_per_step"]) / a["stations"]}
                for a, b in zip(costs, costs[1:])]
    added = [m["us_per_step_station"] for m in marginal]
    results["step_cost_marginal"] = marginal
    results["step_cost_marginal_spread"] = max(added) / min(added)
    print("marginal cost of a station: " + ", ".join(f"{m['stations_from']}->{m['stations_to']} {m['us_per_step_station']:.2f} us" for m in marginal)
          + f" a step: spread {max(added) / min(added):.2f}x", flush=True)
    out = ROOT / "benchmarks" / "vehicle_results.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
