"""Measured rig data: MTS 793 data files and plain CSV/TSV, read into SI and
the product's sign convention (docs/physics.md section 2: extension and tension
positive), with errors that name the file, the line and what is wrong.

An MTS 793 file opens with a header line
``MTS793|<program>|<language>|<version>|<delimiter>|<decimal>|<date sep>|<time sep>|...``
(delimiter code 0 space, 1 comma, 2 tab; decimal point or comma), then, per
data block, a blank line, a ``Data Acquisition`` line, a row of channel names,
a row of units and the data rows; the header may repeat before every block.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ..errors import HydrogasError
from ..files import write_text_atomic
from ..quantities import to_si

#: The channels read by default, by what they mean to the product.
MTS_CHANNELS = {"time": "Running Time", "displacement": "Axial Displacement", "force": "Axial Load"}
SI_UNITS = {"time": "s", "displacement": "m", "force": "N"}
DELIMITERS = {"0": " ", "1": ",", "2": "\t"}
#: How a file's signs map onto the product's: "mts" is the product's own.
CONVENTIONS = {"mts": 1.0, "compression-positive": -1.0}


class RigDataError(HydrogasError, ValueError):
    """A rig file that cannot be read as it claims to be."""


@dataclass(frozen=True)
class RigRecord:
    """One rig record in SI and the product's signs: ``time`` (s),
    ``displacement`` (m, extension +), ``force`` (N, tension +)."""

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    source: str = ""
    blocks: int = 1
    units: dict = field(default_factory=dict)


def _fail(path, line, message) -> RigDataError:
    where = f"{path}:{line}" if line else str(path)
    return RigDataError(f"{where}: {message}")


def _factor(unit: str, key: str, path, line) -> float:
    """The factor from a file's unit to SI for the channel ``key``."""
    text = unit.strip() or "1"
    text = {"sec": "s", "Sec": "s"}.get(text, text)
    try:
        return to_si(f"1 {text}", SI_UNITS[key], f"{key} unit")
    except HydrogasError as exc:
        raise _fail(path, line, f"channel '{key}': unit {unit!r} not understood ({exc})") from None


def _parse_header(text: str, path, line) -> tuple[str, str]:
    fields = text.rstrip("\r\n").split("|")
    if len(fields) < 6 or fields[0] != "MTS793":
        raise _fail(path, line, "not an MTS 793 data file (no 'MTS793|...' header line)")
    code, decimal = fields[4].strip(), fields[5].strip()
    if code not in DELIMITERS:
        raise _fail(path, line, f"unknown delimiter code {code!r} (0 space, 1 comma, 2 tab)")
    if decimal not in (".", ","):
        raise _fail(path, line, f"unknown decimal separator {decimal!r}")
    return DELIMITERS[code], decimal


def _split(text: str, delimiter: str) -> list[str]:
    return text.split() if delimiter == " " else [c.strip() for c in text.rstrip("\r\n").split(delimiter)]


def _number(cell: str, decimal: str, path, line, name: str) -> float:
    text = cell.strip().replace(decimal, ".") if decimal == "," else cell.strip()
    try:
        value = float(text)
    except ValueError:
        raise _fail(path, line, f"channel '{name}': {cell!r} is not a number") from None
    if not math.isfinite(value):
        raise _fail(path, line, f"channel '{name}': {cell!r} is not a finite number")
    return value


def _finish(path, columns: dict, line_of_row: list[int], convention: str, blocks: int, units: dict) -> RigRecord:
    if convention not in CONVENTIONS:
        raise RigDataError(f"convention: {convention!r} is not one of {', '.join(CONVENTIONS)}")
    t, s, f = (np.asarray(columns[k]) for k in ("time", "displacement", "force"))
    if len(t) < 4:
        raise _fail(path, None, f"{len(t)} data rows: at least 4 are needed")
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        i = int(bad[0]) + 1
        raise _fail(path, line_of_row[i], f"time does not increase ({t[i]} s after {t[i - 1]} s)")
    sign = CONVENTIONS[convention]
    return RigRecord(t, sign * s, sign * f, str(path), blocks, units)


def read_mts793(path, channels: Mapping[str, str] | None = None, convention: str = "mts") -> RigRecord:
    """Reads an MTS 793 data file (all its blocks, joined) into a `RigRecord`.

    ``channels`` maps ``time``, ``displacement`` and ``force`` to the file's
    channel names (default `MTS_CHANNELS`); their units row converts them to SI.
    """
    names = {**MTS_CHANNELS, **(channels or {})}
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8-sig", errors="strict").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise RigDataError(f"{path}: cannot read the file ({exc})") from None
    if not lines:
        raise _fail(path, 1, "the file is empty")
    delimiter, decimal = _parse_header(lines[0], path, 1)
    columns: dict[str, list[float]] = {k: [] for k in names}
    line_of_row: list[int] = []
    units: dict[str, str] = {}
    blocks = 0
    i = 1
    while i < len(lines):
        text = lines[i]
        if not text.strip():
            i += 1
            continue
        if text.startswith("MTS793|"):
            delimiter, decimal = _parse_header(text, path, i + 1)
            i += 1
            continue
        if not text.startswith("Data Acquisition"):
            raise _fail(path, i + 1, f"expected a 'Data Acquisition' line to open a block, got {text[:40]!r}")
        if i + 2 >= len(lines):
            raise _fail(path, i + 1, "a block without its channel-name and units rows")
        header = _split(lines[i + 1], delimiter)
        unit_row = _split(lines[i + 2], delimiter)
        index = {}
        for key, name in names.items():
            found = [j for j, h in enumerate(header) if h.lower() == name.lower()]
            if not found:
                raise _fail(path, i + 2, f"no channel {name!r} for {key} (channels: {', '.join(header)})")
            index[key] = found[0]
        if len(unit_row) != len(header):
            raise _fail(path, i + 3, f"{len(unit_row)} units for {len(header)} channels")
        factors = {key: _factor(unit_row[j], key, path, i + 3) for key, j in index.items()}
        units.update({key: unit_row[j] for key, j in index.items()})
        blocks += 1
        i += 3
        while i < len(lines) and lines[i].strip() and not lines[i].startswith(("MTS793|", "Data Acquisition")):
            cells = _split(lines[i], delimiter)
            if len(cells) != len(header):
                raise _fail(path, i + 1, f"a row of {len(cells)} cells where the block has {len(header)} channels (truncated?)")
            for key, j in index.items():
                columns[key].append(_number(cells[j], decimal, path, i + 1, names[key]) * factors[key])
            line_of_row.append(i + 1)
            i += 1
    if blocks == 0:
        raise _fail(path, None, "no data block ('Data Acquisition' line) in the file")
    return _finish(path, columns, line_of_row, convention, blocks, units)


def read_table(
    path,
    columns: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    delimiter: str | None = None,
    convention: str = "mts",
) -> RigRecord:
    """Reads a plain CSV/TSV file with a header row: ``columns`` maps ``time``,
    ``displacement`` and ``force`` to its column names (default the same names),
    ``units`` gives each column's unit (default SI)."""
    names = {"time": "time", "displacement": "displacement", "force": "force", **(columns or {})}
    unit_of = {**SI_UNITS, **(units or {})}
    path = Path(path)
    sep = delimiter or ("\t" if path.suffix.lower() in (".tsv", ".tab") else ",")
    factors = {key: _factor(unit_of[key], key, path, None) for key in names}
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            rows = list(csv.reader(handle, delimiter=sep))
    except (OSError, UnicodeDecodeError) as exc:
        raise RigDataError(f"{path}: cannot read the file ({exc})") from None
    # A metadata header of '#' lines (hydrogas's own CSV files) comes before the column names.
    first = next((i for i, row in enumerate(rows) if not (row and row[0].lstrip().startswith("#"))), len(rows))
    if first == len(rows):
        raise _fail(path, 1, "the file is empty")
    header = [h.strip() for h in rows[first]]
    index = {}
    for key, name in names.items():
        if name not in header:
            raise _fail(path, first + 1, f"no column {name!r} for {key} (columns: {', '.join(header)})")
        index[key] = header.index(name)
    data: dict[str, list[float]] = {k: [] for k in names}
    line_of_row = []
    for n, row in enumerate(rows[first + 1 :], start=first + 2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise _fail(path, n, f"a row of {len(row)} cells where the header has {len(header)} (truncated?)")
        for key, j in index.items():
            data[key].append(_number(row[j], ".", path, n, names[key]) * factors[key])
        line_of_row.append(n)
    return _finish(path, data, line_of_row, convention, 1, dict(unit_of))


def write_mts793(
    path,
    time: Sequence[float],
    displacement: Sequence[float],
    force: Sequence[float],
    locale: str = "ENU",
    blocks: int = 1,
    units: tuple[str, str, str] = ("s", "mm", "kN"),
) -> None:
    """Writes an MTS 793 data file as the MTS software does (``locale`` "ENU":
    tab, decimal point; "DEU": tab, decimal comma), split into ``blocks``, the
    header repeated before each: test fixtures and examples. Inputs are SI."""
    header = {"ENU": "MTS793|MPT|ENU|1|2|.|/|:|1|0|0|A", "DEU": "MTS793|MPT|DEU|1|2|,|.|:|49|1|1|A"}[locale]
    decimal = "," if locale == "DEU" else "."
    scale = [1.0 / to_si(f"1 {u}", SI_UNITS[k], k) for u, k in zip(units, ("time", "displacement", "force"))]
    t, s, f = (np.asarray(x, dtype=float) for x in (time, displacement, force))
    out = []
    for part in np.array_split(np.arange(len(t)), blocks):
        out += [header, "", "Data Acquisition: 12/13/2026 09:00:00 AM", "\t".join(MTS_CHANNELS.values()), "\t".join(units)]
        for k in part:
            cells = [f"{v * c:.12g}".replace(".", decimal) for v, c in zip((t[k], s[k], f[k]), scale)]
            out.append("\t".join(cells))
        out.append("")
    write_text_atomic(path, "\n".join(out))


__all__ = ["MTS_CHANNELS", "RigDataError", "RigRecord", "read_mts793", "read_table", "write_mts793"]
