"""The ``hydrogas`` command: a thin dispatcher over the public API.

Each subcommand calls the functions a Python user would; one module a command
group, each with a ``register(sub)`` that adds its parsers. Errors are one line
on stderr, and so is each warning (a result outside the model's validity
names its time and quantity); exit codes: 0 done, 2 bad input, 3 the solver
failed, 4 a result outside the model's validity under ``--strict``, 1 an
internal error.
"""

from __future__ import annotations

import os
import platform
import signal
import sys
from contextlib import nullcontext

from .. import __version__
from ..errors import HydrogasError, SolverError
from ..files import together
from . import fmu, fv, gas_spring, params, ride, rig, simulate, sweep, testplan
from .common import EXIT_INPUT, EXIT_INTERNAL, EXIT_INVALID, EXIT_SOLVER, Parser, ValidityRecorder

# The command groups, in the order `hydrogas --help` lists them.
COMMANDS = [simulate, testplan, rig, gas_spring, params, fv, ride, sweep, fmu]


def _version() -> str:
    return f"hydrogas {__version__} (Python {platform.python_version()}, {platform.system()} {platform.machine()})"


def build_parser() -> Parser:
    parser = Parser(prog="hydrogas", description="Simulator for hydro-gas suspension units.")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in COMMANDS:
        module.register(sub)
    return parser


class Terminated(BaseException):
    """SIGTERM, raised where the program is so that temporary files go as on Ctrl-C."""


def _terminate(signum, frame):
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    from ..files import remove_empty_planned

    args = build_parser().parse_args(argv)
    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: leave the handler alone
        previous = None
    try:
        code = _run(args)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    if code != 0:
        remove_empty_planned()  # an output folder made for a run that failed goes again
    return code


def _run(args) -> int:
    try:
        # A command's files land together when it is done, or none does (hydrogas.files); a
        # sweep's parts land one by one, so that a run cut short resumes.
        landing = nullcontext() if getattr(args, "incremental", False) else together()
        with ValidityRecorder() as recorder, landing:
            code = args.run(args)
        if code == 0 and recorder.invalid and getattr(args, "strict", False):
            print("hydrogas: error: --strict: a result left the model's validity (see the warning above)", file=sys.stderr)
            return EXIT_INVALID
        return code
    except SolverError as exc:
        print(f"hydrogas: error: {exc}", file=sys.stderr)
        return EXIT_SOLVER
    except HydrogasError as exc:
        print(f"hydrogas: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:  # the reader (head, less) left early: not an error of ours
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("hydrogas: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("hydrogas: terminated", file=sys.stderr)
        return 143
    except MemoryError as exc:
        detail = f": {exc}" if str(exc) else ""
        print(f"hydrogas: error: out of memory{detail}", file=sys.stderr)
        return EXIT_INTERNAL
    except Exception as exc:  # noqa: BLE001 - the one place that turns a bug into one line
        if os.environ.get("HYDROGAS_DEBUG"):
            raise
        print(f"hydrogas: internal error: {type(exc).__name__}: {exc} (HYDROGAS_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL
