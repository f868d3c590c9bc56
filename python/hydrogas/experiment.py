"""Experiments: what the rig imposes on the unit, apart from the unit itself."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ExcitationError
from .quantities import to_si


@dataclass(frozen=True)
class Sine:
    """The MTS rig's sine, ``s(t) = amplitude * sin(2 pi frequency t)`` (docs/physics.md section 5).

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


class Tabulated:
    """A measured displacement history: ``displacement`` (m, extension positive)
    at ``time`` (s), driven through a natural cubic spline (velocity and
    acceleration continuous), as a rig recorded it.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 201)
    >>> Tabulated(t, 0.01 * np.sin(2 * np.pi * t)).duration
    1.0
    """

    def __init__(self, time, displacement, name: str = "tabulated motion"):
        import numpy as np

        t = np.ascontiguousarray(time, dtype=float)
        s = np.ascontiguousarray(displacement, dtype=float)
        if t.ndim != 1 or s.shape != t.shape:
            raise ExcitationError(f"{name}: time and displacement must be 1-d arrays of one length, got {t.shape} and {s.shape}")
        if len(t) < 4:
            raise ExcitationError(f"{name}: needs at least 4 samples, got {len(t)}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(s))):
            raise ExcitationError(f"{name}: a sample is not a finite number")
        if np.any(np.diff(t) <= 0):
            i = int(np.argmax(np.diff(t) <= 0)) + 1
            raise ExcitationError(f"{name}: time must increase, sample {i} at {t[i]} s follows {t[i - 1]} s")
        self.time, self.displacement, self.name = t, s, name

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    def label(self) -> str:
        return f"{self.name} ({len(self.time)} samples, {self.duration:g} s)"
