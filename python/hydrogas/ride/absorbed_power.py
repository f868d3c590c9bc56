"""Absorbed power: the mean power a seated body takes from vertical seat vibration
(docs/vehicle.md section 6.3).

Pradko and Lee's absorbed power (1966-68) is the power dissipated in a seated
body driven at the seat; the NATO Reference Mobility Model reads a vehicle's
ride-limited speed where it reaches 6 W. Their tabulated coefficients could not be
found in a source this project can cite and check (docs/vehicle.md section 6.3
says which were looked for), so hydrogas computes the same quantity from its
definition with a named body model: the power the seat delivers to a linear
apparent-mass model of the seated body,

    P = sum_f K(f) |A(f)|^2,     K(f) = Re Z(j w) / w^2,

where ``A(f)`` is the r.m.s. seat acceleration in each frequency line and
``Z = F / V`` the body's driving-point impedance. The model is Fairley and
Griffin's (J. Biomech. 22, 1989) single-degree-of-freedom apparent mass: a mass
``m0`` moving with the seat, and ``m1`` on a spring ``k`` and damper ``c``,

    Z(j w) = j w (m0 + m1 (k + j w c) / (k - m1 w^2 + j w c)).

It peaks at about 5 Hz and falls either side, as the measured absorbed power of
seated subjects does (Mansfield and Griffin, J. Sound Vib. 215, 1998: a peak near
5 Hz and slopes either side). Its level is that model's, not Pradko and Lee's
table's: the 6 W limit is read on it as the mobility studies read theirs, and
docs/vehicle.md section 6.3 states the difference as unknown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import HydrogasError

#: The 6 W tolerance limit of absorbed power (NATO Reference Mobility Model, after Pradko and Lee).
LIMIT_W = 6.0


@dataclass(frozen=True)
class BodyModel:
    """A seated body's vertical apparent mass: ``m0`` (kg) rigid on the seat, ``m1`` (kg)
    on ``k`` (N/m) and ``c`` (N s/m). Defaults: Fairley and Griffin (1989), mean of
    their subjects (values as quoted in docs/vehicle.md section 6.3)."""

    m0: float = 6.0
    m1: float = 45.6
    k: float = 44130.0
    c: float = 1485.0

    def impedance(self, frequency) -> np.ndarray:
        w = 2 * np.pi * np.asarray(frequency, dtype=float)
        transmissibility = (self.k + 1j * w * self.c) / (self.k - self.m1 * w**2 + 1j * w * self.c)
        return 1j * w * (self.m0 + self.m1 * transmissibility)

    def coefficient(self, frequency) -> np.ndarray:
        """``K(f)`` (W per (m/s^2)^2 r.m.s.): the mean power absorbed from a sine seat
        acceleration of 1 m/s^2 r.m.s. at ``frequency``; 0 at 0 Hz."""
        f = np.asarray(frequency, dtype=float)
        w = 2 * np.pi * f
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.real(self.impedance(f)) / w**2
        return np.where(f > 0, k, 0.0)


DEFAULT_BODY = BodyModel()


def absorbed_power(acceleration, sample_rate: float, body: BodyModel = DEFAULT_BODY) -> float:
    """Mean absorbed power (W) of a vertical seat acceleration record (m/s^2, evenly sampled):
    the record's r.m.s. spectrum weighted by ``K(f)`` (the mean is taken out: a constant
    acceleration delivers no power)."""
    x = np.asarray(acceleration, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise HydrogasError("acceleration: must be a 1-d array of at least 2 samples")
    if not (sample_rate > 0 and math.isfinite(sample_rate)):
        raise HydrogasError(f"sample_rate: must be positive, got {sample_rate!r}")
    n = len(x)
    spectrum = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(n, 1.0 / sample_rate)
    # One-sided mean square in each line: 2 |X_k|^2 / n^2, except at 0 and (even n) Nyquist.
    ms = 2.0 * np.abs(spectrum) ** 2 / n**2
    ms[0] /= 2.0
    if n % 2 == 0:
        ms[-1] /= 2.0
    return float(np.sum(body.coefficient(f) * ms))


__all__ = ["BodyModel", "DEFAULT_BODY", "LIMIT_W", "absorbed_power"]
