"""Design sweeps: many designs of a unit, each under one experiment, on this
machine or on a Dask cluster, resumable, with sensitivity analysis.

>>> import hydrogas as hg
>>> sweep = hg.Sweep.from_text('''
... unit = "bmr"
... measures = ["peak_force_rebound"]
... [factors]
... "gas.pressure" = { values = ["9 MPa", "11 MPa"] }
... [design]
... kind = "grid"
... [experiment]
... kind = "sine"
... frequency = "2 Hz"
... amplitude = "25 mm"
... cycles = 2
... points_per_cycle = 90
... ''')
>>> result = sweep.run()
>>> len(result.frame), bool(result.frame["valid"].all())
(2, True)

The modules: `spec` (the sweep file), `experiments` (what a design undergoes),
`designs` (the samplers), `execute` (chunks here or on Dask), `storage` (the
Parquet dataset), `sensitivity` (SALib's indices), `figures`.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..errors import HydrogasError
from . import designs as _designs
from . import execute, sensitivity
from .experiments import KINDS as EXPERIMENT_KINDS
from .experiments import Experiment, PlanExperiment, RideExperiment
from .spec import DESIGNS, DISTRIBUTIONS, Factor, SweepSpec, check, resolve
from .spec import load as _load_spec
from .spec import parse as _parse_spec
from .storage import Store

#: Points a chunk holds by default: big enough that the engine's cost per task is small,
#: small enough that a killed run loses little and a cluster's workers stay busy.
CHUNK_POINTS = 128


class Sweep:
    """A checked sweep: its file, base unit, designs and their keys."""

    def __init__(self, spec: SweepSpec):
        self.spec = spec
        self.base, self.fixed = check(spec)
        self.designs = _designs.generate(spec)
        if not len(self.designs):
            raise HydrogasError(f"{spec.path or 'sweep'}: empty design: no design to run")
        model, values = getattr(self.base, "model", "extended"), dict(getattr(self.base, "values", {}))
        merged = {**values, **self.fixed}
        own = getattr(spec.experiment, "resolve", None)
        self.overrides = [{**self.fixed, **(own(v, self.base) if own else resolve(v, merged, model))} for v in self.designs.values]
        self.keys = execute.design_keys(self.base, spec.experiment, spec.solver, spec.traces, self.overrides)

    @classmethod
    def from_toml(cls, path: "str | Path") -> "Sweep":
        """Reads and checks a sweep file (one-line `ParameterError` on anything wrong)."""
        return cls(_load_spec(path))

    @classmethod
    def from_text(cls, text: str, path: "str | Path | None" = None) -> "Sweep":
        return cls(_parse_spec(text, Path(path) if path else None))

    def __len__(self) -> int:
        return len(self.designs)

    @property
    def points(self) -> int:
        return self.spec.experiment.point_count()

    def design_table(self):
        """One row a design: its index, key, factor values and (sampled designs) its unit-cube coordinates."""
        import pandas as pd

        frame = pd.DataFrame(self.designs.values)
        frame.insert(0, "key", self.keys)
        frame.insert(0, "design", range(len(frame)))
        if self.designs.unit is not None:
            for j, key in enumerate(self.spec.factor_keys):
                frame[f"u[{key}]"] = self.designs.unit[:, j]
        return frame

    def chunks(self, done: set[str], size: int | None = None) -> list[list]:
        """The designs still to run, once each (equal designs share a key), in chunks."""
        size = size or self.spec.chunk or max(1, math.ceil(CHUNK_POINTS / self.points))
        seen = set(done)
        todo = []
        for key, values, overrides in zip(self.keys, self.designs.values, self.overrides):
            if key not in seen:
                seen.add(key)
                todo.append((key, values, overrides))
        return [todo[i : i + size] for i in range(0, len(todo), size)]

    def run(self, output: "str | Path | None" = None, client=None, *, progress: Callable[[int, int], None] | None = None,
            chunk: int | None = None) -> "SweepResult":
        """Runs what is missing from ``output`` (a folder; a temporary one if None)
        here, or on ``client`` (a `dask.distributed.Client`), and returns the results."""
        if output is None:
            with tempfile.TemporaryDirectory(prefix="hydrogas-sweep-") as tmp:
                result = self.run(tmp, client, progress=progress, chunk=chunk)
                result.frame  # read before the folder goes
                result.store = None
                return result
        store = Store(output)
        with store:
            from ..files import write_text_atomic

            write_text_atomic(store.folder / "sweep.toml", self.spec.text)
            store.write_frame(self.design_table(), "designs.parquet")
            done = store.done_keys() & set(self.keys)
            unique = len(set(self.keys))
            chunks = self.chunks(done, chunk)
            state = {"done": len(done), "ran": 0}
            if progress:
                progress(state["done"], unique)
            payload = execute.payload_of(self.base, self.spec.experiment, self.spec.solver, self.spec.traces, self.spec.factor_keys)

            def finished(chunk_designs, frame):
                store.write_part(frame, execute.chunk_name(chunk_designs))
                state["done"] += len(chunk_designs)
                state["ran"] += len(chunk_designs)
                if progress:
                    progress(state["done"], unique)

            if client is None:
                execute.run_local(payload, chunks, finished)
            else:
                execute.run_dask(client, payload, chunks, finished)
        return SweepResult(self, store, ran=state["ran"], reused=len(done))


@dataclass
class SweepResult:
    """A sweep's rows: ``frame`` (pandas; one row a design and point, ``design``
    its index), ``dataset()`` (xarray, for grids), and the analyses."""

    sweep: Sweep
    store: Store | None
    ran: int = 0
    reused: int = 0

    def __post_init__(self):
        self._frame = None

    @property
    def frame(self):
        if self._frame is None:
            self._frame = load_frame(self.sweep, self.store)
        return self._frame

    def dataset(self):
        """The measures over the grid: an xarray Dataset with the factors and the points as coordinates."""
        return grid_dataset(self.sweep, self.frame)

    def counts(self) -> dict:
        s = self.frame.drop_duplicates("design")
        by = self.frame.groupby("status").size().to_dict()
        return {"designs": len(s), "rows": len(self.frame), **{k: int(v) for k, v in by.items()}}

    def sensitivity(self):
        return sensitivity.analyse(self.sweep, self.frame)

    def write(self, folder: "str | Path | None" = None, figures: bool = True) -> list[Path]:
        """The analyses and figures into ``folder`` (the sweep's folder by default)."""
        from . import figures as _figures

        folder = Path(folder) if folder else self.store.folder
        written = sensitivity.write(self.sweep, self.frame, folder)
        if self.sweep.spec.design.kind == "grid":
            from ..files import write_atomic

            ds = self.dataset()
            written.append(write_atomic(folder / "grid.nc", lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf")))
        if figures:
            written += _figures.write_all(self.sweep, self.frame, folder / "figures")
        return written


def load_frame(sweep: Sweep, store: Store):
    """The rows of every design of ``sweep`` in design order (equal designs share their rows)."""
    import pandas as pd

    rows = store.read(set(sweep.keys))
    designs = pd.DataFrame({"design": range(len(sweep.keys)), "key": sweep.keys})
    if rows.empty:
        return designs.iloc[0:0]
    rows = rows.drop(columns=[c for c in sweep.spec.factor_keys if c in rows.columns])
    values = pd.DataFrame(sweep.designs.values)
    designs = pd.concat([designs, values], axis=1)
    rows = rows.drop_duplicates(["key", "point"])  # a key is in one part only; never let a stray copy double a row
    frame = designs.merge(rows, on="key", how="inner")
    return frame.sort_values(["design", "point"], kind="stable").reset_index(drop=True)


def grid_dataset(sweep: Sweep, frame):
    import xarray as xr

    spec = sweep.spec
    if spec.design.kind != "grid":
        raise HydrogasError("the results form a grid only for a grid design")
    points = [c for c in spec.experiment.point_names() if c in frame.columns and frame[c].nunique() > 1]
    if not points:
        points = ["point"]
    dims = spec.factor_keys + points
    keep = [m for m in spec.measures if m in frame.columns and frame[m].dtype.kind in "fiub"]
    table = frame.set_index(dims)[keep + ["status"]]
    ds = xr.Dataset.from_dataframe(table)
    for f in spec.factors:
        if f.unit and f.unit != "1":
            ds[f.key].attrs["units"] = f.unit
    ds.attrs.update(name=spec.name, unit=str(getattr(sweep.base, "name", sweep.base)), version=execute.version_tag())
    return ds


__all__ = ["DESIGNS", "DISTRIBUTIONS", "EXPERIMENT_KINDS", "Experiment", "Factor", "PlanExperiment", "RideExperiment", "Sweep", "SweepResult", "SweepSpec"]
