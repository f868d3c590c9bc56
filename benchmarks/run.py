"""Benchmark of the simulator core on the paper's test plan (README figures).

Runs the plan (1-5 Hz x 10-50 mm, 5 cycles of 720 samples each, one point
after another on one core) in

- the hydrogas core (RODAS4P, analytic Jacobian, in Rust), also at tolerances
  between the rivals' so that each rival meets the core's run of equal accuracy,
- SciPy's solve_ivp: LSODA and Radau, each with the analytic Jacobian
  (tests/reference/scipy_model.py, an independent implementation),
- a C harness of the same equations on SUNDIALS CVODE (BDF, dense Newton,
  analytic Jacobian; benchmarks/cvode),

at matched tolerances (rtol, and atol = rtol times each state's scale), and
prints time, steps and the largest force error of each against a tight
reference (CVODE at rtol 1e-11, itself checked against SciPy LSODA at 1e-10).
Then the single-point time, the batch time, the whole `hydrogas test-plan`
command and the cost of a step against the cost of its parts. Writes benchmarks/results.json.

    python benchmarks/run.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import cpu_model  # benchmarks/machine.py: this folder is the script's first import path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import hydrogas as hg  # noqa: E402
from reference.scipy_model import BMR, simulate_sine  # noqa: E402

PLAN = [(f, a / 1000) for f in (1, 2, 3, 4, 5) for a in (10, 20, 30, 40, 50)]
CYCLES, PPC = 5, 720


def machine() -> dict:
    cpu = cpu_model()
    import scipy

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "hydrogas": hg.__version__,
    }


def cvode_binary() -> str:
    out = subprocess.run(["bash", str(ROOT / "benchmarks/cvode/build.sh")], check=True, capture_output=True, text=True)
    return out.stdout.strip().splitlines()[-1]


def run_cvode(binary: str, f: float, a: float, rtol: float, repeat: int = 3) -> dict:
    with tempfile.NamedTemporaryFile(suffix=".csv") as tmp:
        out = subprocess.run(
            [binary, "--frequency", repr(f), "--amplitude", repr(a), "--cycles", str(CYCLES),
             "--points-per-cycle", str(PPC), "--rtol", repr(rtol), "--repeat", str(repeat), "--output", tmp.name],
            check=True, capture_output=True, text=True,
        )
        info = json.loads(out.stdout)
        force = np.loadtxt(tmp.name, delimiter=",", skiprows=1, usecols=1)
    return {"seconds": info["seconds"], "steps": info["steps"], "force": force}


def best_time(fn, repeat: int):
    best, result = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def run_core(unit, f, a, rtol, atol, repeat=5) -> dict:
    settings = hg.SolverSettings(rtol=rtol, atol=atol)
    seconds, res = best_time(lambda: hg.simulate(unit, hg.Sine(f, a), CYCLES, PPC, solver=settings), repeat)
    return {"seconds": seconds, "steps": res.stats["accepted_steps"] + res.stats["rejected_steps"], "force": res.force}


def run_scipy(method, f, a, rtol) -> dict:
    out = simulate_sine(BMR, f, a, cycles=CYCLES, points_per_cycle=PPC, rtol=rtol, method=method, use_jacobian=True)
    return {"seconds": out["seconds"], "steps": out["nsteps"], "force": out["force"]}


def plan_row(name, rtol, runs, refs):
    seconds = sum(r["seconds"] for r in runs)
    steps = sum(r["steps"] for r in runs)
    errors = [np.max(np.abs(r["force"] - ref)) for r, ref in zip(runs, refs)]
    rel = [e / np.ptp(ref[-PPC - 1:]) for e, ref in zip(errors, refs)]
    return {"solver": name, "rtol": rtol, "seconds": seconds, "steps": steps,
            "max_force_error_N": float(max(errors)), "max_error_of_peak_to_peak": float(max(rel))}


def core_example(name: str, *args: str):
    """The JSON a measuring example of the core prints (crates/hydrogas-core/examples)."""
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "hydrogas-core", "--example", name, "--", *args],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)


def step_cost() -> dict:
    return core_example("step_cost", "2", "0.025", "1e-5")


def fit_benchmark() -> float:
    """Seconds for the nine-record, three-parameter fit of the test suite's rig data."""
    truth = hg.load_unit("bmr")
    rng = np.random.default_rng(11)
    records = []
    for f in (1.0, 2.0, 3.0):
        for a in (0.01, 0.02, 0.03):
            r = hg.simulate(truth, hg.Sine(f, a), cycles=4, points_per_cycle=720)
            noise = rng.normal(0.0, 0.01 * np.ptp(r.force), len(r.force))
            records.append(hg.RigRecord(r.time + 0.37, 1.003 * r.displacement, r.force + noise))
    start = truth.with_overrides({"orifice.discharge_coefficient": 0.6, "gas.pressure": "9.5 MPa", "oil.bulk_modulus": 1.1e9})
    t = time.perf_counter()
    hg.fit(start, records, ["orifice.discharge_coefficient", "gas.pressure", "oil.bulk_modulus"])
    return time.perf_counter() - t


def plan_time(unit, sines, repeat: int = 10) -> dict:
    """Best of ``repeat`` runs of the plan, one point after another, at the defaults."""
    seconds, runs = best_time(lambda: [hg.simulate(unit, s, CYCLES, PPC) for s in sines], repeat)
    return {"seconds": seconds, "steps": sum(r.stats["accepted_steps"] + r.stats["rejected_steps"] for r in runs)}


def gas_models(sines) -> dict:
    """The plan under each gas model in each unit model, against that model's polytropic gas."""
    out = {}
    for base in ("bmr", "bmr-extended"):
        polytropic = plan_time(hg.load_unit(base), sines)
        out[f"{base}, polytropic"] = polytropic
        for gas, extra in (("thermal", {"gas.time_constant": "1.5 s"}), ("real", {"gas.time_constant": "1.5 s"}), ("real", {})):
            row = plan_time(hg.load_unit(base, overrides={"gas.model": gas, **extra}), sines)
            row["ratio"] = row["seconds"] / polytropic["seconds"]
            label = f"{base}, {gas}" + (", tau 1.5 s" if extra else ", adiabatic")
            out[label] = row
            print(f"{label}: the plan in {row['seconds'] * 1e3:.1f} ms, {row['steps']} steps, "
                  f"{row['ratio']:.2f}x the polytropic gas ({polytropic['seconds'] * 1e3:.1f} ms)")
    return out


def nitrogen_costs() -> dict:
    """ns per pressure of real nitrogen at (rho, T): the core's table and exact
    equation (timed in the core), and CoolProp's nitrogen called from Python."""
    import CoolProp

    core = core_example("nitrogen_cost")
    state = CoolProp.AbstractState("HEOS", "Nitrogen")
    rng = np.random.default_rng(3)
    points = list(zip(rng.uniform(95, 135, 5000), rng.uniform(278, 308, 5000)))

    def coolprop():
        for r, t in points:
            state.update(CoolProp.DmassT_INPUTS, r, t)
            state.p()

    seconds, _ = best_time(coolprop, 3)
    return {"core_table": core["table_ns"], "core_exact": core["exact_ns"], "tile_build_us": core["tile_build_us"],
            "coolprop_python": seconds / len(points) * 1e9}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one tolerance, no Radau: a minute instead of several")
    args = parser.parse_args()
    info = {"machine": machine(), "plan": "1-5 Hz x 10-50 mm, 5 cycles x 720 samples, sequential on one core"}
    print(json.dumps(info["machine"]))
    unit = hg.load_unit("bmr")
    binary = cvode_binary()

    print("reference: CVODE at rtol 1e-11 ...", flush=True)
    refs = [run_cvode(binary, f, a, 1e-11, repeat=1)["force"] for f, a in PLAN]
    check = simulate_sine(BMR, 2.0, 0.02, cycles=CYCLES, points_per_cycle=PPC, rtol=1e-10, method="LSODA")["force"]
    info["reference_check_N"] = float(np.max(np.abs(check - refs[PLAN.index((2, 0.02))])))
    print(f"  reference against SciPy LSODA at 1e-10 (2 Hz / 20 mm): {info['reference_check_N']:.2e} N")

    tolerances = [1e-6] if args.quick else [1e-5, 1e-6, 1e-7]
    rows = []
    for rtol in tolerances:
        contenders = {
            "hydrogas core": lambda f, a: run_core(unit, f, a, rtol, rtol),
            "CVODE (C, BDF)": lambda f, a: run_cvode(binary, f, a, rtol),
            "SciPy LSODA": lambda f, a: run_scipy("LSODA", f, a, rtol),
        }
        if not args.quick and rtol == 1e-6:
            contenders["SciPy Radau"] = lambda f, a: run_scipy("Radau", f, a, rtol)
        for name, fn in contenders.items():
            print(f"rtol {rtol:g}: {name} ...", flush=True)
            rows.append(plan_row(name, rtol, [fn(f, a) for f, a in PLAN], refs))
    # The core's front between those tolerances: each rival is then matched
    # with the core's fastest run at an error no larger than its own.
    for rtol in ([2e-6, 1.5e-6] if args.quick else [9e-6, 8e-6, 7e-6, 5e-6, 3e-6, 2e-6, 1.5e-6, 7e-7, 5e-7, 3e-7, 2e-7]):
        print(f"rtol {rtol:g}: hydrogas core ...", flush=True)
        rows.append(plan_row("hydrogas core", rtol, [run_core(unit, f, a, rtol, rtol) for f, a in PLAN], refs))
    rows.append(plan_row("hydrogas core, defaults", hg.simulation.DEFAULT_RTOL,
                         [run_core(unit, f, a, hg.simulation.DEFAULT_RTOL, hg.simulation.DEFAULT_ATOL) for f, a in PLAN], refs))
    info["plan_runs"] = rows

    print("\n| solver | rtol | plan time (s) | steps | max force error (N) | of peak-to-peak |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['solver']} | {r['rtol']:g} | {r['seconds']:.4f} | {r['steps']} | {r['max_force_error_N']:.3g} | {r['max_error_of_peak_to_peak']:.1e} |")

    # Speed-ups at equal or better accuracy: for each rival run, the core's
    # fastest run whose error is no larger.
    core_runs = [r for r in rows if r["solver"].startswith("hydrogas")]
    info["speedups"] = []
    print()
    for r in rows:
        if r["solver"].startswith("hydrogas"):
            continue
        ok = [c for c in core_runs if c["max_force_error_N"] <= r["max_force_error_N"]]
        if not ok:
            print(f"{r['solver']} at rtol {r['rtol']:g}: no core run as accurate")
            continue
        best = min(ok, key=lambda c: c["seconds"])
        ratio = r["seconds"] / best["seconds"]
        info["speedups"].append({"against": r["solver"], "rtol": r["rtol"], "core_rtol": best["rtol"], "speedup": ratio})
        print(f"core ({best['solver']}, rtol {best['rtol']:g}, {best['max_force_error_N']:.3g} N) is {ratio:.0f}x faster than "
              f"{r['solver']} at rtol {r['rtol']:g} ({r['max_force_error_N']:.3g} N)")

    # The extended model (issue: at most 2x the paper model on the plan), same settings.
    sines_plan = [hg.Sine(f, a) for f, a in PLAN]
    models = {"paper (bmr)": unit, "extended, neutral extras": unit.with_overrides({"model": "extended"}),
              "extended (bmr-extended)": hg.load_unit("bmr-extended")}
    info["models_plan_s"] = {}
    print()
    for name, u in models.items():
        info["models_plan_s"][name] = plan_time(u, sines_plan)
        ratio = info["models_plan_s"][name]["seconds"] / info["models_plan_s"]["paper (bmr)"]["seconds"]
        print(f"{name}: the plan in {info['models_plan_s'][name]['seconds'] * 1e3:.1f} ms, "
              f"{info['models_plan_s'][name]['steps']} steps, {ratio:.2f}x the paper model")

    # The gas models (issue: thermal and real at most 1.5x the polytropic gas on the plan).
    info["gas_models_plan_s"] = gas_models(sines_plan)
    info["nitrogen_property_ns"] = nitrogen_costs()
    n = info["nitrogen_property_ns"]
    print(f"real-gas nitrogen, one (rho, T) -> P: the core's table {n['core_table']:.0f} ns, the core's exact equation "
          f"{n['core_exact']:.0f} ns, CoolProp from Python {n['coolprop_python']:.0f} ns; a table tile built in {n['tile_build_us']:.0f} us")

    single, _ = best_time(lambda: hg.simulate(unit, hg.Sine(2.0, 0.025), CYCLES, PPC), 50)
    sines = [hg.Sine(f, a) for f, a in PLAN]
    batch, _ = best_time(lambda: hg.simulate_batch(unit, sines, CYCLES, PPC), 10)
    info["single_point_2hz_25mm_ms"] = single * 1e3
    info["batch_plan_ms"] = batch * 1e3
    print(f"\none 2 Hz / 25 mm point, 5 cycles, defaults, from Python: {single * 1e3:.2f} ms")
    print(f"the 25-point plan as one batch on {os.cpu_count()} cores, defaults: {batch * 1e3:.1f} ms")

    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "hydrogas", "test-plan", "--output", tmp], check=True, capture_output=True)
        info["test_plan_command_s"] = time.perf_counter() - t
    print(f"`hydrogas test-plan` on the paper's plan, figures and report included: {info['test_plan_command_s']:.1f} s")

    # Issue: a nine-file, three-parameter fit in at most 20 s.
    info["fit_nine_files_s"] = fit_benchmark()
    print(f"fit of orifice.discharge_coefficient, gas.pressure, oil.bulk_modulus to 9 rig files: {info['fit_nine_files_s']:.1f} s")

    # The measurement that chose the integrator's coefficients (README, design).
    info["methods"] = core_example("methods")
    print("\n| method | rtol | steps | max force error (N) |\n|---|---|---|---|")
    for r in info["methods"]:
        print(f"| {r['method']} | {r['rtol']:g} | {r['steps']} | {r['max_force_error_N']:.3g} |")

    cost = step_cost()
    info["step_cost"] = cost
    print(f"cost of a step (2 Hz / 25 mm, rtol 1e-5): {cost['ns_per_step']:.0f} ns with output, "
          f"stepping alone {cost['steps_only_seconds'] / (cost['accepted_steps'] + cost['rejected_steps']) * 1e9:.0f} ns; "
          f"its parts (rhs {cost['ns_rhs']:.0f} ns x {cost['rhs_evals']}, Jacobian and df/dt {cost['ns_jacobian']:.0f} ns, "
          f"LU {cost['ns_lu']:.0f} ns, solve {cost['ns_solve']:.0f} ns): stepping is {cost['overhead_ratio']:.2f}x its parts")

    (ROOT / "benchmarks/results.json").write_text(json.dumps(info, indent=2) + "\n")
    print("wrote benchmarks/results.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
