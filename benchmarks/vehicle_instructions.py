"""Instructions a step of the vehicle core for 2, 4, 8 and 16 stations (callgrind).

The cost of a step independent of the machine's state: on a shared virtual machine the
same binary's CPU time for one ride moved 1.8x within minutes, more than the spread
this measures. Runs crates/hydrogas-core/examples/vehicle_cost (direct-mounted BMR
units along a 4 m hull, ISO 8608 class D at 30 km/h, 10 s, rtol 3e-4) under
callgrind with collection inside the integrator only (`rodas::integrate`: the road, the static
solve and the recorder's set-up are outside it; `ride` itself is inlined into its callers), three rides
a count as the example makes them; a ride of one sample (the static solve, the setup)
is subtracted. Writes benchmarks/vehicle_instructions.json.

    python benchmarks/vehicle_instructions.py     (needs valgrind; builds the example)
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from machine import cpu_model

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "target" / "release" / "examples" / "vehicle_cost"
RIDES = 3  # the example rides each vehicle three times


def collected(n: int, seconds: float) -> tuple[int, int]:
    """(instructions inside `ride`, steps of one ride) for n stations over `seconds` of road."""
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cg", "--toggle-collect=*rodas*integrate*",
                              str(EXAMPLE), str(n), "3e-4", "1e-6", str(seconds)], capture_output=True, text=True, check=True)
    instructions = int(re.search(r"Collected : (\d+)", out.stderr).group(1))
    run = json.loads(out.stdout.strip().splitlines()[-1])
    return instructions, run["accepted_steps"] + run["rejected_steps"]


def main() -> None:
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "hydrogas-core", "--example", "vehicle_cost"], cwd=ROOT, check=True)
    rows = []
    for n in (2, 4, 8, 16):
        total, steps = collected(n, 10.0)
        setup, _ = collected(n, 0.005)
        per_step = (total - setup) / RIDES / steps
        rows.append({"stations": n, "steps": steps, "instructions_per_step": per_step, "instructions_per_step_station": per_step / n})
        print(f"{n:2d} stations: {steps} steps, {per_step:,.0f} instructions a step, {per_step / n:,.0f} a station", flush=True)
    per = [r["instructions_per_step_station"] for r in rows]
    marginal = [(b["instructions_per_step"] - a["instructions_per_step"]) / a["stations"] for a, b in zip(rows, rows[1:])]
    result = {"cpu": cpu_model(), "runs": rows, "spread_per_station": max(per) / min(per),
              "marginal_per_station": marginal, "spread_marginal": max(marginal) / min(marginal)}
    print(f"a station's share: spread {result['spread_per_station']:.2f}x; marginal cost of a station "
          + ", ".join(f"{m:,.0f}" for m in marginal) + f": spread {result['spread_marginal']:.3f}x")
    (ROOT / "benchmarks" / "vehicle_instructions.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    sys.exit(main())
