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
#: ``--strict``: a result outside the model's validity (docs/physics.md section 6).
EXIT_INVALID = 4


class Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line, and every option's default in its help."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")

    def add_argument(self, *args, **kwargs):
        """As argparse's; a help text that does not state its default gets ``(default: %(default)s)``."""
        text, default = kwargs.get("help"), kwargs.get("default")
        if (text and text is not argparse.SUPPRESS and "%(default)" not in text
                and default not in (None, False, argparse.SUPPRESS) and kwargs.get("action") not in ("help", "version")):
            kwargs["help"] = f"{text} (default: %(default)s)"
        return super().add_argument(*args, **kwargs)


def unit_options(p):
    p.add_argument("--unit", default="bmr", help="built-in unit name or parameter file (TOML)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help='override a parameter, e.g. "gas.pressure=12 MPa" (repeatable; default: none, the unit as loaded)')


def solver_options(p):
    """``--rtol``, ``--atol``, ``--method``, ``--step-budget``: every command that simulates takes them
    (and `strict_option`'s ``--strict``, added apart)."""
    from ..simulation import DEFAULT_RTOL, DEFAULT_STEP_BUDGET, LOOSEST_TOLERANCE, WARN_TOLERANCE

    g = p.add_argument_group("solver")
    g.add_argument("--rtol", type=float, default=None,
                   help=f"relative tolerance of the solver (default {DEFAULT_RTOL:g}; refused above {LOOSEST_TOLERANCE:g}, "
                        f"a warning above {WARN_TOLERANCE:g})")
    g.add_argument("--atol", type=float, default=None,
                   help="absolute tolerance, relative to each state's size (the gas pressure for the pressures); "
                        "default rtol / 100, so a tighter --rtol tightens it too")
    g.add_argument("--method", default="rodas4p", help="the integrator: rodas4p (default) or rodas4")
    g.add_argument("--step-budget", type=int, default=None,
                   help=f"most solver steps a run may take (default {DEFAULT_STEP_BUDGET}); a run that would need more "
                        "is refused before it starts")


def strict_option(p):
    p.add_argument("--strict", action="store_true",
                   help=f"exit with code {EXIT_INVALID} when any result leaves the model's validity (default: warn on stderr, exit 0)")


def solver_from_args(args, default=None):
    """The `SolverSettings` of ``--rtol``, ``--atol``, ``--method``, ``--step-budget``; what is not
    given comes from ``default`` (`SolverSettings()` if None), but for ``atol``, which follows a given ``--rtol``."""
    from ..simulation import SolverSettings

    given = {name: getattr(args, name, None) for name in ("rtol", "atol", "method", "step_budget")}
    given = {k: v for k, v in given.items() if v is not None}
    if default is None:
        return SolverSettings(**given)
    base = default.as_dict()
    if "rtol" in given and "atol" not in given:
        base.pop("atol")
    return SolverSettings(**{**base, **given})


class ValidityRecorder:
    """Prints each warning as one line on stderr as it comes (``hydrogas: warning: ...``)
    and remembers whether any said a result left the model's validity (for ``--strict``)."""

    def __init__(self):
        self.invalid = 0
        self._seen: set[str] = set()

    def __enter__(self):
        import warnings

        self._catcher = warnings.catch_warnings()
        self._catcher.__enter__()
        warnings.simplefilter("always")
        warnings.showwarning = self._show
        return self

    def __exit__(self, *exc):
        return self._catcher.__exit__(*exc)

    def _show(self, message, category, filename, lineno, file=None, line=None):
        from ..validity import ValidityWarning

        text = str(message)
        if issubclass(category, ValidityWarning):
            self.invalid += 1
        if text in self._seen:
            return
        self._seen.add(text)
        print(f"hydrogas: warning: {text}", file=sys.stderr)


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
