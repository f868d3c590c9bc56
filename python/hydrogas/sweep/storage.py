"""A sweep's folder: its results as a Parquet dataset, written as chunks finish.

Layout of ``DIR``::

    results/part-<hash>.parquet   one file a finished chunk: one row a design and point
    designs.parquet               every design: its index, key and factor values
    grid.nc                       (grids) the measures as an xarray Dataset, factors as coordinates
    sweep.toml                    the sweep file that made it

Each part is written aside under a hidden name and renamed into place
(`hydrogas.files.write_atomic`), so a part is whole or absent: a run killed at
any moment leaves only whole parts and hidden leftovers, which the next run
clears. A lock (``flock`` on ``DIR/.lock``, released by the system when the
process dies) keeps two runs from writing one folder at once.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import HydrogasError
from ..files import write_atomic

PARTS = "results"


class Store:
    def __init__(self, folder: "str | Path"):
        self.folder = Path(folder)
        self.parts = self.folder / PARTS
        self._lock = None

    def open(self) -> "Store":
        """Creates the folders, takes the lock and clears what a killed run left half-written."""
        import fcntl

        try:
            self.parts.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise HydrogasError(f"output '{self.folder}': cannot create the folder ({exc.strerror})") from None
        if not os.access(self.parts, os.W_OK):
            raise HydrogasError(f"output '{self.folder}': the folder is not writable")
        lock = open(self.folder / ".lock", "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            raise HydrogasError(f"output '{self.folder}': another sweep is writing this folder") from None
        self._lock = lock
        for leftover in list(self.parts.glob(".part-*")) + list(self.folder.glob(".designs.*")):
            leftover.unlink(missing_ok=True)
        return self

    def close(self) -> None:
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def __enter__(self):
        return self.open()

    def __exit__(self, *exc):
        self.close()

    def part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet")) if self.parts.is_dir() else []

    def done_keys(self) -> set[str]:
        """The keys of every design some whole part holds."""
        import pyarrow.parquet as pq

        keys: set[str] = set()
        for f in self.part_files():
            keys.update(pq.read_table(f, columns=["key"]).column("key").to_pylist())
        return keys

    def write_part(self, frame, name: str) -> Path:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(frame, preserve_index=False)
        return write_atomic(self.parts / f"part-{name}.parquet", lambda tmp: pq.write_table(table, tmp))

    def write_frame(self, frame, name: str) -> Path:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(frame, preserve_index=False)
        return write_atomic(self.folder / name, lambda tmp: pq.write_table(table, tmp))

    def read(self, keys=None):
        """Every row of every part (of ``keys`` only, when given) as a DataFrame."""
        import pandas as pd
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        tables = []
        wanted = None if keys is None else pa.array(sorted(set(keys)))
        for f in self.part_files():
            t = pq.read_table(f)
            if wanted is not None:
                t = t.filter(pc.is_in(t.column("key"), value_set=wanted))
            if t.num_rows:
                tables.append(t)
        if not tables:
            return pd.DataFrame()
        return pa.concat_tables(tables, promote_options="default").to_pandas()
