"""Experiments: what the rig imposes on the unit, apart from the unit itself."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ExcitationError
from .quantities import to_si


@dataclass(frozen=True)
class Sine:
    """The MTS rig's sine, ``s(t) = amplitude * sin(2 pi frequency t)`` (MODEL.md section 5).

    ``frequency`` in Hz and ``amplitude`` in m, or strings with units
    (``Sine("2 Hz", "25 mm")``).

    Examples
    --------
    >>> Sine(2.0, "25 mm").amplitude
    0.025
    >>> round(Sine(2.0, 0.025).peak_velocity, 4)
    0.3142
    """

    frequency: float
    amplitude: float

    def __post_init__(self):
        try:
            f = to_si(self.frequency, "Hz", "frequency")
            a = to_si(self.amplitude, "m", "amplitude")
        except ValueError as exc:
            raise ExcitationError(str(exc)) from None
        if not f > 0:
            raise ExcitationError(f"frequency: must be positive, got {f} Hz")
        if not a >= 0:
            raise ExcitationError(f"amplitude: must be zero or positive, got {a} m")
        object.__setattr__(self, "frequency", f)
        object.__setattr__(self, "amplitude", a)

    @property
    def omega(self) -> float:
        """Angular frequency (rad/s)."""
        return 2 * math.pi * self.frequency

    @property
    def period(self) -> float:
        return 1.0 / self.frequency

    @property
    def peak_velocity(self) -> float:
        """``A omega`` (m/s)."""
        return self.amplitude * self.omega

    def label(self) -> str:
        return f"{self.frequency:g} Hz / {self.amplitude * 1e3:g} mm"
