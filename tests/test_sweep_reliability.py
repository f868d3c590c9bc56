"""Sweeps survive what happens to long runs: a Dask worker process killed mid-sweep,
the whole command killed (SIGKILL) mid-sweep and run again."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pyarrow.parquet as pq

import hydrogas as hg

# Many small chunks, so that a kill lands while most of the sweep is still to run.
SPEC = """
name = "reliability"
measures = ["peak_force_rebound", "peak_damping_force_compression", "max(p1-p2)"]
chunk = {chunk}
[factors]
"gas.pressure" = {{ range = ["8 MPa", "12 MPa"] }}
"orifice.discharge_coefficient" = {{ range = [0.5, 0.8] }}
"gas.volume" = {{ distribution = "normal", mean = "1.35 L", std = "0.5 L", low = "0.15 L", high = "2.5 L" }}
[design]
kind = "latin-hypercube"
samples = {samples}
seed = 9
[experiment]
kind = "plan"
frequencies = [2, 5]
amplitudes = ["40 mm"]
cycles = 3
points_per_cycle = 120
"""


def rows_of(folder):
    return pd.read_parquet(folder / "results").sort_values(["key", "point"]).reset_index(drop=True)


def test_a_worker_killed_mid_sweep_changes_nothing(tmp_path):
    from distributed import Client, LocalCluster

    sweep = hg.Sweep.from_text(SPEC.format(chunk=2, samples=120))
    local = sweep.run(tmp_path / "local").frame
    assert (local["status"] == "failed").any()  # the small gas volumes cannot take 40 mm: kept, with a reason
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, env={"RAYON_NUM_THREADS": "1"})
    try:
        with Client(cluster) as client:
            pids = client.run(os.getpid)
            killed = {}

            def progress(done, total):
                if not killed and done >= total // 4:
                    victim = sorted(pids.values())[0]
                    os.kill(victim, signal.SIGKILL)
                    killed["pid"] = victim

            result = sweep.run(tmp_path / "dask", client, progress=progress)
            assert killed, "the sweep finished before a worker could be killed"
            client.wait_for_workers(2, timeout=60)
            assert killed["pid"] not in client.run(os.getpid).values()  # it died; the nanny started another
    finally:
        cluster.close()
    pd.testing.assert_frame_equal(result.frame, local, check_exact=True)
    raw = rows_of(tmp_path / "dask")
    assert len(raw) == 120 * 2 and not raw.duplicated(["key", "point"]).any()
    assert sorted(raw["key"].unique()) == sorted(set(sweep.keys))


def test_the_command_killed_mid_sweep_then_run_again_is_complete_and_identical(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.format(chunk=4, samples=800))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "hydrogas", "sweep", str(spec), "--output", str(out), "--no-figures"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    parts = out / "results"
    while time.monotonic() < deadline and proc.poll() is None:
        if parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 10:
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the sweep finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    whole = list(parts.glob("part-*.parquet"))
    assert 10 <= len(whole) < 200
    for f in whole:  # every part a killed run left is whole
        pq.read_table(f)
    again = subprocess.run(cmd, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert "already done" in again.stdout
    assert not list(parts.glob(".*"))  # no leftovers of the killed run's writes
    fresh = subprocess.run([*cmd[:-3], "--output", str(tmp_path / "fresh"), "--no-figures"], capture_output=True, text=True)
    assert fresh.returncode == 0, fresh.stderr
    resumed, uninterrupted = rows_of(out), rows_of(tmp_path / "fresh")
    assert len(resumed) == 800 * 2 and not resumed.duplicated(["key", "point"]).any()
    pd.testing.assert_frame_equal(resumed, uninterrupted, check_exact=True)
