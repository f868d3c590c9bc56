"""Validation and timing of rig-data identification (issue 16; README "Rig data").

The records are tests/rig_cases.py's: the independent SciPy model (tests/reference)
through the project's generator (hydrogas.rig.synth): 10 um of displacement noise at
512 samples/s, 1 % force noise, a displacement channel 0.5 % long.

- speed: the nine-record, three-parameter fit (the model driven by the motion
  estimate), best of --repeat runs; the block bootstrap of 200 resamples on top;
- coverage: --draws seeded noise draws of the nine records (default 20): how often
  the Jacobian's and the bootstrap's 95 % intervals hold every truth, and the
  largest error of each parameter;
- a 4 ms channel lag fitted alongside on the nine records;
- the 30 s ISO 8608 class D drive fitted over its whole length;
- with --raw, the fit driven by the raw samples (what issue 16 found).

    python benchmarks/rig_validation.py [--draws 20] [--repeat 3] [--raw]

Writes benchmarks/rig_results.json.
"""

from __future__ import annotations

import argparse
import json
import platform
import os
import sys
import time
from pathlib import Path

from machine import cpu_model  # benchmarks/machine.py: this folder is the script's first import path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import hydrogas as hg  # noqa: E402
import rig_cases as rc  # noqa: E402


def cpu() -> str:
    return f"{cpu_model()}, {os.cpu_count()} CPU(s)"


def summary(result) -> dict:
    return {"errors": {k: float(v) for k, v in rc.relative_errors(result).items()},
            "covers": rc.covers(result), "covers_jacobian": rc.covers(result, "jacobian"),
            "evaluations": result.evaluations, "lag": result.lag,
            "intervals": {e.key: [e.low, e.high] for e in result.estimates}}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--raw", action="store_true")
    args = ap.parse_args()
    out = {"machine": cpu(), "python": platform.python_version()}
    t0 = time.perf_counter()
    nine = rc.nine_records(seed=0)
    out["reference_seconds"] = time.perf_counter() - t0
    start = rc.start_unit()

    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        result = hg.fit(start, nine, rc.PARAMS)
        times.append(time.perf_counter() - t0)
    out["nine_record_fit_seconds"] = min(times)
    out["nine_record_fit_all_seconds"] = times
    out["nine_record_fit"] = summary(result)
    print(f"nine-record fit: {min(times):.2f} s (best of {args.repeat}: {', '.join(f'{t:.2f}' for t in times)}), "
          f"{result.evaluations} evaluations; errors {out['nine_record_fit']['errors']}")

    t0 = time.perf_counter()
    boot = hg.fit(start, nine, rc.PARAMS, intervals="bootstrap", resamples=200)
    out["nine_record_fit_with_bootstrap_seconds"] = time.perf_counter() - t0
    from hydrogas.rig.bootstrap import block_bootstrap

    plans = boot.plans
    blocks = np.concatenate([1_000_000 * i + p.blocks() for i, p in enumerate(plans)])
    jac = np.random.default_rng(0).normal(size=(len(blocks), 4))
    t0 = time.perf_counter()
    block_bootstrap(jac, np.random.default_rng(1).normal(size=len(blocks)), blocks, np.ones(4), 200, 0)
    out["bootstrap_200_seconds"] = time.perf_counter() - t0
    print(f"fit with 200 bootstrap resamples: {out['nine_record_fit_with_bootstrap_seconds']:.2f} s "
          f"(the resampling alone {out['bootstrap_200_seconds'] * 1e3:.1f} ms)")

    draws = []
    for seed in range(args.draws):
        t0 = time.perf_counter()
        r = hg.fit(start, rc.nine_records(seed=1 + seed), rc.PARAMS, intervals="bootstrap", resamples=200, seed=seed)
        s = summary(r)
        s["seconds"] = time.perf_counter() - t0
        draws.append(s)
        print(f"draw {seed}: bootstrap covers {all(s['covers'].values())}, jacobian covers "
              f"{all(s['covers_jacobian'].values())}, largest error {max(abs(v) for v in s['errors'].values()):.4f}")
    out["draws"] = draws
    out["coverage"] = {
        "draws": args.draws,
        "bootstrap_all_covered": sum(all(d["covers"].values()) for d in draws),
        "jacobian_all_covered": sum(all(d["covers_jacobian"].values()) for d in draws),
        "per_key_bootstrap": {k: sum(d["covers"][k] for d in draws) for k in draws[0]["covers"]} if draws else {},
        "per_key_jacobian": {k: sum(d["covers_jacobian"][k] for d in draws) for k in draws[0]["covers"]} if draws else {},
        "largest_error": {k: max(abs(d["errors"][k]) for d in draws) for k in draws[0]["errors"]} if draws else {},
    }
    print("coverage:", out["coverage"])

    lagged = rc.nine_records(seed=50, lag=0.004)
    t0 = time.perf_counter()
    r = hg.fit(start, lagged, rc.PARAMS, lag="fit")
    out["lag_fit"] = dict(summary(r), seconds=time.perf_counter() - t0)
    print(f"4 ms lag fitted on nine records: {r.lag * 1e3:.3f} ms; errors {out['lag_fit']['errors']}")

    t0 = time.perf_counter()
    road = rc.road_record()
    out["road_reference_seconds"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    r = hg.fit(start, [road], rc.PARAMS)
    out["road_fit"] = dict(summary(r), seconds=time.perf_counter() - t0, motion=r.plans[0].motion.describe())
    print(f"30 s road: {out['road_fit']['seconds']:.1f} s; {out['road_fit']['motion']}; errors {out['road_fit']['errors']}")

    if args.raw:
        t0 = time.perf_counter()
        r = hg.fit(start, nine, rc.PARAMS, motion="raw")
        out["raw_fit"] = dict(summary(r), seconds=time.perf_counter() - t0)
        print(f"raw motion: errors {out['raw_fit']['errors']}")

    (ROOT / "benchmarks" / "rig_results.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
