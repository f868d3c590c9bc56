"""Output names for the records of one run: each from the record's whole file
name (``bmr_2.5hz.dat`` gives ``bmr_2.5hz``, not ``bmr_2``), unique across the
run (``good.csv`` and ``good.dat`` give ``good.csv`` and ``good.dat``; the same
name from two folders gets ``_2``, ``_3``...)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

#: Characters a file name may not carry on some system (and control characters).
_UNSAFE = re.compile(r'[\x00-\x1f/\\:*?"<>|]')


def _clean(text: str) -> str:
    text = _UNSAFE.sub("_", text).strip()
    # A leading dot would hide the file; a name of dots is no name.
    text = text.lstrip(".")
    return text or "record"


def unique_stems(sources: Sequence[str]) -> list[str]:
    """One name a record, from its whole stem; with its suffix where stems meet; numbered where names still meet."""
    paths = [Path(str(s)) for s in sources]
    stems = [_clean(p.stem if p.suffix else p.name) for p in paths]
    names = []
    for i, (p, stem) in enumerate(zip(paths, stems)):
        names.append(_clean(p.name) if stems.count(stem) > 1 else stem)
    out, seen = [], {}
    for name in names:
        key = name.lower()  # case-insensitive file systems
        seen[key] = seen.get(key, 0) + 1
        out.append(name if seen[key] == 1 else f"{name}_{seen[key]}")
    # A numbered name may itself meet a record's own name: number again.
    final, taken = [], set()
    for name in out:
        candidate, n = name, 2
        while candidate.lower() in taken:
            candidate, n = f"{name}_{n}", n + 1
        taken.add(candidate.lower())
        final.append(candidate)
    return final


def figure_paths(folder: Path, prefix: str, name: str, formats: Sequence[str]) -> list[Path]:
    """``folder / f"{prefix}{name}.{fmt}"`` for each format (a name's dots kept: no ``with_suffix``)."""
    return [Path(folder) / f"{prefix}{name}.{fmt}" for fmt in formats]


__all__ = ["figure_paths", "unique_stems"]
