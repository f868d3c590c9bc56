"""Experiments: what the rig imposes on the unit, apart from the unit itself."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .display import human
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

    @classmethod
    def from_peak_velocity(cls, peak_velocity, stroke) -> "Sine":
        """The sine of a damper test as the industry specifies it: its peak velocity
        (m/s) and its stroke, the travel from one end to the other (m, twice the
        amplitude), so ``f = v / (pi * stroke)``.

        >>> s = Sine.from_peak_velocity("0.5 m/s", "50 mm")
        >>> round(s.frequency, 4), s.amplitude
        (3.1831, 0.025)
        """
        v, stroke_m = _peak_and_stroke(peak_velocity, stroke)
        return cls(v / (math.pi * stroke_m), stroke_m / 2)

    @property
    def stroke(self) -> float:
        """End-to-end travel (m): twice the amplitude."""
        return 2 * self.amplitude

    def label(self) -> str:
        return f"{self.frequency:g} Hz / {self.amplitude * 1e3:g} mm"

    def core_motion(self) -> tuple[str, list[float]]:
        return "sine", [self.frequency, self.amplitude]

    def sample_times(self, cycles: int, points_per_cycle: int):
        import numpy as np

        return np.arange(cycles * points_per_cycle + 1) * (self.period / points_per_cycle)


def _peak_and_stroke(peak_velocity, stroke) -> tuple[float, float]:
    try:
        v = to_si(peak_velocity, "m/s", "peak velocity")
        travel = to_si(stroke, "m", "stroke")
    except ValueError as exc:
        raise ExcitationError(str(exc)) from None
    if not v > 0:
        raise ExcitationError(f"peak velocity: must be positive, got {human(v, 'm/s')}")
    if not travel > 0:
        raise ExcitationError(f"stroke: must be positive, got {human(travel, 'm')}")
    return v, travel


@dataclass(frozen=True)
class Triangle:
    """Constant velocity between the ends of the stroke: the damper rig's triangle
    wave (docs/physics.md section 5), ``peak_velocity`` (m/s) and ``stroke``
    (end-to-end travel, m), values or strings with units.

    A true triangle would reverse the velocity in no time, an infinite
    acceleration no rig (and no stiff solver) can follow; this one turns around
    on a quarter-sine within ``rounding`` times the amplitude of each end
    (default 0.1: 90 % of the stroke at constant velocity), so the acceleration
    is continuous and at most ``v^2 / (rounding * amplitude)``. ``rounding=1``
    is the sine of the same peak velocity and stroke.

    Examples
    --------
    >>> t = Triangle("0.2 m/s", "50 mm")
    >>> t.amplitude, round(t.period, 4)
    (0.025, 0.5285)
    """

    peak_velocity: float
    stroke: float
    rounding: float = 0.1

    def __post_init__(self):
        v, travel = _peak_and_stroke(self.peak_velocity, self.stroke)
        r = self.rounding
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not 0 < r <= 1:
            raise ExcitationError(f"rounding: must lie in (0, 1], got {r!r}")
        object.__setattr__(self, "peak_velocity", v)
        object.__setattr__(self, "stroke", travel)
        object.__setattr__(self, "rounding", float(r))

    @property
    def amplitude(self) -> float:
        return self.stroke / 2

    @property
    def period(self) -> float:
        """``4 (A - delta) / v + 2 pi delta / v``, ``delta = rounding * A``."""
        a, d, v = self.amplitude, self.rounding * self.amplitude, self.peak_velocity
        return 4 * (a - d) / v + 2 * math.pi * d / v

    @property
    def frequency(self) -> float:
        return 1.0 / self.period

    @property
    def peak_acceleration(self) -> float:
        return self.peak_velocity**2 / (self.rounding * self.amplitude)

    def label(self) -> str:
        return f"triangle {human(self.peak_velocity, 'm/s')} / {human(self.stroke * 1e3, 'mm')} stroke"

    def core_motion(self) -> tuple[str, list[float]]:
        return "triangle", [self.peak_velocity, self.amplitude, self.rounding]

    def sample_times(self, cycles: int, points_per_cycle: int):
        import numpy as np

        return np.arange(cycles * points_per_cycle + 1) * (self.period / points_per_cycle)


@dataclass(frozen=True)
class Step:
    """A displacement step from rest at mid-stroke: ``height`` (m, extension
    positive) reached over ``rise_time`` on a quintic smoothstep (velocity and
    acceleration zero at both ends, so continuous: docs/physics.md section 5),
    after ``delay``, then held for ``hold``. Values or strings with units.

    `simulate` runs it over ``delay + rise_time + hold``, sampled
    ``points_per_cycle + 1`` times (or at ``times``).

    Examples
    --------
    >>> Step("20 mm", "50 ms").duration
    1.05
    """

    height: float
    rise_time: float = 0.05
    hold: float = 1.0
    delay: float = 0.0
    period = None  # not periodic

    def __post_init__(self):
        try:
            values = {name: to_si(getattr(self, name), unit, name.replace("_", " ")) for name, unit in
                      (("height", "m"), ("rise_time", "s"), ("hold", "s"), ("delay", "s"))}
        except ValueError as exc:
            raise ExcitationError(str(exc)) from None
        if not values["rise_time"] > 0:
            raise ExcitationError(f"rise time: must be positive, got {human(values['rise_time'], 's')}")
        for name in ("hold", "delay"):
            if not values[name] >= 0:
                raise ExcitationError(f"{name}: must be zero or positive, got {human(values[name], 's')}")
        for name, v in values.items():
            object.__setattr__(self, name, v)

    @property
    def amplitude(self) -> float:
        return abs(self.height)

    @property
    def duration(self) -> float:
        return self.delay + self.rise_time + self.hold

    @property
    def peak_velocity(self) -> float:
        """``15 h / (8 rise_time)``."""
        return 15 * abs(self.height) / (8 * self.rise_time)

    def label(self) -> str:
        return f"step {human(self.height * 1e3, 'mm')} in {human(self.rise_time * 1e3, 'ms')}"

    def core_motion(self) -> tuple[str, list[float]]:
        return "step", [self.height, self.rise_time, self.delay]

    def sample_times(self, points: int, _unused: int | None = None):
        import numpy as np

        return np.linspace(0.0, self.duration, int(points) + 1)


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
