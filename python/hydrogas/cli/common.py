"""What every command shares: one-line errors, the unit options, output checks,
lists with units, the progress bar."""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

from ..errors import HydrogasError

EXIT_INPUT, EXIT_SOLVER, EXIT_INTERNAL = 2, 3, 1


class Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def unit_options(p):
    p.add_argument("--unit", default="bmr", help="built-in unit name or parameter file (TOML); default bmr")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help='override a parameter, e.g. "gas.pressure=12 MPa"')


def overrides(pairs: list[str]) -> dict[str, str]:
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise HydrogasError(f"--set {pair!r}: expected KEY=VALUE, such as gas.pressure=12MPa")
        out[key.strip()] = value.strip()
    return out


def load_from_args(args):
    from ..parameters import load_unit

    return load_unit(args.unit, overrides=overrides(args.set))


def check_output_file(path: str, what: str = "output") -> Path:
    """Fails before any work when ``path`` cannot be written."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise HydrogasError(f"{what} '{path}': is a folder, not a file")
    if not folder.is_dir():
        raise HydrogasError(f"{what} '{path}': the folder '{folder}' does not exist")
    if not os.access(folder, os.W_OK):
        raise HydrogasError(f"{what} '{path}': the folder '{folder}' is not writable")
    return p


def check_output_dir(path: str) -> Path:
    """Creates ``path`` if need be; fails before any work when it cannot be written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise HydrogasError(f"output '{path}': exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HydrogasError(f"output '{path}': cannot create the folder ({exc.strerror})") from None
    if not os.access(p, os.W_OK):
        raise HydrogasError(f"output '{path}': the folder is not writable")
    return p


def split_list(text: str) -> list[str]:
    """``"10,20,30mm"`` -> ``["10 mm", "20 mm", "30 mm"]``: a unit on the last item
    applies to the bare numbers before it; an item with its own unit keeps it."""
    items = [i.strip() for i in text.split(",")]
    if any(not i for i in items):
        raise HydrogasError(f"{text!r}: an empty item in the list")
    match = re.match(r"^[-+0-9.eE]+\s*(.*)$", items[-1])
    unit = match.group(1).strip() if match else ""
    bare = re.compile(r"^[-+]?[0-9.]+([eE][-+]?[0-9]+)?$")
    return [f"{i} {unit}" if unit and bare.match(i) else i for i in items]


def progress_bar(total: int, what: str):
    """A tqdm bar on a terminal, nothing elsewhere."""
    from tqdm import tqdm

    return tqdm(total=total, desc=what, unit="step", disable=not sys.stderr.isatty(), leave=False, file=sys.stderr)
