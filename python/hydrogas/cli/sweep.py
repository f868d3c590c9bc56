"""``hydrogas sweep``: many designs under one experiment, here or on Dask, resumable."""

from __future__ import annotations

import os
import re

from ..errors import HydrogasError
from .common import check_output_dir, progress_bar


def _local_workers(text: str) -> int | None:
    m = re.fullmatch(r"local(?::(\d+))?", text.strip())
    if not m:
        raise HydrogasError(f"--dask {text!r}: expected local or local:N (or --scheduler ADDRESS to join a cluster)")
    if m.group(1) is None:
        return None
    n = int(m.group(1))
    if n < 1:
        raise HydrogasError(f"--dask {text!r}: N must be at least 1")
    return n


def cmd_sweep(args) -> int:
    from ..sweep import Sweep

    if args.workers is not None and args.workers < 1:
        raise HydrogasError(f"--workers: must be at least 1, got {args.workers}")
    if args.chunk is not None and args.chunk < 1:
        raise HydrogasError(f"--chunk: must be at least 1, got {args.chunk}")
    local = _local_workers(args.dask) if args.dask else None
    sweep = Sweep.from_toml(args.spec)  # every check of the file, before any work
    if args.workers is not None and not (args.dask or args.scheduler):
        # The core's threads in this process (read when its thread pool starts: before the first batch).
        os.environ["RAYON_NUM_THREADS"] = str(args.workers)
    client = None
    if args.scheduler or args.dask:
        from ..sweep.execute import connect

        client = connect(scheduler=args.scheduler, local=local, threads=args.workers)
    try:
        out = check_output_dir(args.output)
    except HydrogasError:
        if client is not None:
            client.close()
        raise
    unique = len(set(sweep.keys))
    where = args.scheduler or (f"a LocalCluster of {len(client.nthreads())} processes" if client else "this machine")
    print(f"{sweep.spec.name}: {len(sweep)} designs ({sweep.spec.design.kind}) x {sweep.points} points, on {where}")
    try:
        with progress_bar(unique, "designs") as bar:
            state = {"done": 0}

            def moved(done, total):
                bar.update(done - state["done"])
                state["done"] = done

            result = sweep.run(out, client, progress=moved, chunk=args.chunk)
    finally:
        if client is not None:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None and args.dask:
                cluster.close()
    counts = result.counts()
    print(f"ran {result.ran} designs, {result.reused} already done in {out}")
    bad = {k: counts.get(k, 0) for k in ("invalid", "failed")}
    print(f"{counts['rows']} rows: {counts.get('ok', 0)} ok, {bad['invalid']} outside the model's validity, {bad['failed']} failed (each with its reason)")
    written = result.write(out, figures=not args.no_figures)
    print(f"wrote results/ (Parquet), designs.parquet and {len(written)} tables and figures to {out}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("sweep", help="run a design sweep (grid, Latin hypercube, Sobol, Morris, Monte Carlo) from a TOML file")
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep file")
    p.add_argument("--output", required=True, help="folder of the results, required (made if missing; a second run finishes what is missing)")
    p.add_argument("--workers", type=int, help="the core's threads (here: default all cores; with --dask local:N: cores/N each)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="join a Dask cluster, e.g. tcp://host:8786 (default: run here)")
    where.add_argument("--dask", metavar="local:N", help="start a Dask LocalCluster of N worker processes (default: run here)")
    p.add_argument("--chunk", type=int, help="designs a task (default: about 128 runs a task)")
    p.add_argument("--no-figures", action="store_true", help="write the tables only (off by default: tables and figures)")
    p.set_defaults(run=cmd_sweep, incremental=True)
