"""The exceptions of hydrogas: one base class, one subclass per kind of failure.

The compiled core raises these same classes, so a caller catches
``hydrogas.HydrogasError`` for anything the tool itself refuses.
"""

from __future__ import annotations


class HydrogasError(Exception):
    """Base class of every error hydrogas raises on purpose."""


class ParameterError(HydrogasError, ValueError):
    """A parameter file, key or value that cannot describe a unit."""

    def __init__(self, message: str, key: str | None = None):
        super().__init__(message)
        self.key = key


class ExcitationError(HydrogasError, ValueError):
    """A motion that is malformed or drives the unit past its stroke."""


class SolverError(HydrogasError, RuntimeError):
    """The integrator could not go on; carries where it stopped and the state."""

    def __init__(self, message: str, time: float | None = None, state: list[float] | None = None):
        super().__init__(message)
        self.time = time
        self.state = state


class OutputError(HydrogasError):
    """An output that cannot be written: an unwritable place, a full device."""


class ResourceError(HydrogasError):
    """A run that would need more memory than it may take: refused before it starts."""
