"""What every command shares: one-line errors, the unit options, output checks,
lists with units, the progress bar."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..errors import HydrogasError

EXIT_INPUT, EXIT_SOLVER, EXIT_INTERNAL = 2, 3, 1


class Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line; a value that starts with a minus
    and a digit (``--amplitude -5mm``) is a value, not an option."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def unit_options(p):
    p.add_argument("--unit", default="bmr", help="built-in unit name or parameter file (TOML); default bmr")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help='override a parameter, e.g. "gas.pressure=12 MPa"')
    p.add_argument("--memory-limit", metavar="SIZE",
                   help="largest memory a run may need, e.g. 8GB or none (default 80 %% of what the process may take; "
                        "also HYDROGAS_MEMORY_LIMIT)")


def overrides(pairs: list[str]) -> dict[str, str]:
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise HydrogasError(f"--set {pair!r}: expected KEY=VALUE, such as gas.pressure=12MPa")
        out[key.strip()] = value.strip()
    return out


def load_from_args(args):
    from ..memory import set_limit
    from ..parameters import load_unit

    set_limit(getattr(args, "memory_limit", None))
    return load_unit(args.unit, overrides=overrides(args.set))


def check_output_file(path: str, what: str = "output") -> Path:
    """Fails before any work when ``path`` cannot be written (hydrogas.files:
    ``-`` is standard output, FIFOs and devices are written through, a symlink is followed)."""
    from ..files import check_writable_file

    return check_writable_file(path, what)


def check_figure_file(path: str, what: str = "plot") -> Path:
    """As `check_output_file`, and the suffix must be a figure format matplotlib writes."""
    from ..files import is_special

    p = check_output_file(path, what)
    if not is_special(path):
        formats = figure_formats()
        suffix = p.suffix.lower().lstrip(".")
        if suffix not in formats:
            raise HydrogasError(f"{what} '{path}': unknown figure format {('.' + suffix) if suffix else '(no suffix)'!r}; "
                                f"known: {', '.join(sorted(formats))}")
    return p


def figure_formats() -> set[str]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return set(FigureCanvasAgg(Figure()).get_supported_filetypes())


def check_output_dir(path: str) -> Path:
    """Fails before any work when ``path`` cannot be an output folder; the
    folder is made on the first write into it and removed again if a failure
    leaves it empty (hydrogas.files.plan_folder)."""
    from ..files import check_writable_folder

    return check_writable_folder(path)


def split_list(text: str) -> list[str]:
    """``"10,20,30mm"`` -> ``["10 mm", "20 mm", "30 mm"]``: a unit on the last item
    applies to the bare numbers before it; an item with its own unit keeps it."""
    from ..quantities import MAX_LENGTH, parse

    if len(text) > 100 * MAX_LENGTH:
        raise HydrogasError(f"{text[:40]!r}...: a list of {len(text)} characters is too long")
    items = [i.strip() for i in text.split(",")]
    if any(not i for i in items):
        raise HydrogasError(f"{text!r}: an empty item in the list")
    unit = parse(items[-1], "the list's last item").unit_text
    bare = re.compile(r"^[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?$")
    return [f"{i} {unit}" if unit and bare.match(i) else i for i in items]


def progress_bar(total: int, what: str):
    """A tqdm bar on a terminal, nothing elsewhere."""
    from tqdm import tqdm

    return tqdm(total=total, desc=what, unit="step", disable=not sys.stderr.isatty(), leave=False, file=sys.stderr)
