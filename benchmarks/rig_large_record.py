"""`hydrogas compare` on a long record (issue 12: 1.4 million rows took 54 s with no
progress and wrote a 455 MB SVG): the time of each stage and the size of what is written.

    python benchmarks/rig_large_record.py [--rows 1400000]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import hydrogas as hg


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, default=1_400_000)
    args = ap.parse_args()
    cycles = 200
    per = max(4, args.rows // cycles)
    with tempfile.TemporaryDirectory() as tmp:
        run = hg.simulate(hg.load_unit("bmr"), hg.Sine(2.0, 0.02), cycles=cycles, points_per_cycle=per)
        path = Path(tmp) / "long record.dat"
        t0 = time.perf_counter()
        hg.write_mts793(path, run.time, run.displacement, run.force)
        print(f"wrote {len(run.time)} rows ({path.stat().st_size / 1e6:.0f} MB) in {time.perf_counter() - t0:.1f} s")
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "hydrogas", "compare", str(path), "--output", str(Path(tmp) / "o")],
                           capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        print(r.stdout.strip())
        if r.returncode:
            print(r.stderr)
            return 1
        sizes = {p.name: p.stat().st_size for p in (Path(tmp) / "o").iterdir()}
        print(f"compare: {seconds:.1f} s; files: " + ", ".join(f"{k} {v / 1e3:.0f} kB" for k, v in sorted(sizes.items())))
        for stage, call in (("read", lambda: hg.read_mts793(path)),):
            t0 = time.perf_counter()
            rec = call()
            print(f"  {stage}: {time.perf_counter() - t0:.1f} s")
        t0 = time.perf_counter()
        est = hg.estimate_motion(rec.time, rec.displacement)
        print(f"  motion estimate: {time.perf_counter() - t0:.1f} s ({est.describe()})")
        t0 = time.perf_counter()
        hg.compare(hg.load_unit("bmr"), rec, motion=est)
        print(f"  compare (simulation and metrics): {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
