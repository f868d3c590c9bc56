"""What every command shares: one-line errors, the unit options, output checks,
lists with units, the progress bar."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..errors import HydrogasError

EXIT_INPUT, EXIT_SOLVER, EXIT_INTERNAL = 2, 3, 1
#: ``--strict``: a result outside the model's validity (docs/physics.md section 6).
EXIT_INVALID = 4


class Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line, and every option's default in its
    help; a value that starts with a minus and a digit (``--amplitude -5mm``) is
    a value, not an option."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")

    def add_argument(self, *args, **kwargs):
        """As argparse's; a help text that does not state its default gets ``(default: %(default)s)``,
        a required option's ``(required)``, a switch's ``(default: off)``."""
        text, default = kwargs.get("help"), kwargs.get("default")
        if text and text is not argparse.SUPPRESS and kwargs.get("action") not in ("help", "version"):
            says_default = "default" in text.lower()
            if kwargs.get("required") and "required" not in text:
                text += " (required)"
            elif kwargs.get("action") == "store_true" and not says_default:
                text += " (default: off)"
            elif default not in (None, False, argparse.SUPPRESS) and not says_default:
                text += " (default: %(default)s)"
            kwargs["help"] = text
        return super().add_argument(*args, **kwargs)


def unit_options(p):
    p.add_argument("--unit", default="bmr", help="built-in unit name or parameter file (TOML)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help='override a parameter, e.g. "gas.pressure=12 MPa" (repeatable; default: none, the unit as loaded)')
    p.add_argument("--memory-limit", metavar="SIZE",
                   help="largest memory a run may need, e.g. 8GB or none (default: 80 %% of what the process may take; "
                        "also the environment variable HYDROGAS_MEMORY_LIMIT)")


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
    g.add_argument("--method", default="rodas4p", help="the integrator: rodas4p (default), rodas4 or rodas3")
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

        from ..simulation import AccuracyWarning
        from ..validity import ValidityWarning

        self._catcher = warnings.catch_warnings()
        self._catcher.__enter__()
        for category in (ValidityWarning, AccuracyWarning):
            warnings.simplefilter("always", category)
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
