"""A run's memory, estimated before it starts and refused past a limit.

The limit is, by default, 80 % of the smaller of the machine's memory and
what this process may still take (``ulimit -v``, RLIMIT_AS, less what it
already holds). A user raises or lowers it with ``--memory-limit`` on the
command line or the environment variable ``HYDROGAS_MEMORY_LIMIT`` (a size:
``8GB``, ``512 MiB``, a bare number of bytes; ``none`` for no limit). An
allocation that fails anyway (in the core too) is a `MemoryError`, which the
command line reports in one line, exit 1.
"""

from __future__ import annotations

import os
import resource

from .errors import ParameterError, ResourceError

ENV = "HYDROGAS_MEMORY_LIMIT"
_limit: float | None = None  # set by set_limit (the command line's --memory-limit)
_UNSET = object()


def parse_size(text: str, what: str) -> float:
    """``"8GB"`` -> 8e9 bytes; ``"none"`` -> inf."""
    from .quantities import to_si

    if str(text).strip().lower() in ("none", "inf", "unlimited"):
        return float("inf")
    value = to_si(text, "B", what)
    if not value > 0:
        raise ParameterError(f"{what}: must be a positive size such as 8GB, got {text!r}")
    return value


def set_limit(text: "str | None") -> None:
    """Sets the limit from a size string (None: back to the environment's or the default)."""
    global _limit
    _limit = None if text is None else parse_size(text, "--memory-limit")


def _available() -> float:
    """What this process may still take: the machine's memory, and its address-space limit."""
    try:
        machine = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError):
        machine = float("inf")
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return machine
    try:
        with open("/proc/self/statm") as handle:
            held = int(handle.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError):
        held = 0
    return min(machine, max(soft - held, 0))


def limit() -> tuple[float, str]:
    """The limit in bytes and where it comes from."""
    if _limit is not None:
        return _limit, "--memory-limit"
    env = os.environ.get(ENV)
    if env:
        return parse_size(env, ENV), ENV
    return 0.8 * _available(), "80 % of the memory this process may take"


def human_bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def check_memory(needed: float, what: str) -> None:
    """Refuses (`ResourceError`, before any work) a run that needs more than the limit."""
    cap, source = limit()
    if needed > cap:
        raise ResourceError(
            f"{what} needs about {human_bytes(needed)} of memory, more than the limit of {human_bytes(cap)} ({source}); "
            f"record fewer samples (fewer cycles or points per cycle), or raise the limit with --memory-limit or {ENV}"
        )
