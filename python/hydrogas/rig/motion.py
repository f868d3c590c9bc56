"""An estimate of the true motion behind a rig's displacement channel.

A displacement transducer adds noise to what the actuator did. Driving the model
with the raw samples puts that noise into the velocity, and the orifice turns it
into force: an errors-in-variables bias that a fit pays for with wrong
parameters. The model is driven instead by an estimate of the motion:

- ``harmonic``: a periodic record (a sine test) is a sum of harmonics of one
  fundamental. The fundamental comes from the spectrum's peak, refined by least
  squares; harmonics are kept while their amplitude stands above the noise
  (four standard errors of an amplitude estimated from the record's samples).
- ``smooth``: any other record (a road profile, a random drive) is low-passed
  forward and back (zero phase: it delays nothing) with a cut-off the record
  sets: where its spectrum sinks into the channel's noise floor. (A smoothing
  spline by generalised cross-validation, SciPy's ``make_smoothing_spline``,
  was tried: on a 30 s record at 512 samples/s it took 27-44 s and its GCV
  search failed as ill-posed.)
- ``raw``: the samples themselves (a natural cubic spline through them).

The velocity is the derivative of the same estimate. ``auto`` takes
``harmonic`` when the harmonic fit leaves no more than the channel's noise
(measured independently, from the record's third differences), else ``smooth``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import HydrogasError

MOTIONS = ("auto", "raw", "harmonic", "smooth")
#: The most harmonics a periodic estimate tries.
MAX_HARMONICS = 25
#: A harmonic is kept when its amplitude exceeds this many standard errors.
SIGNIFICANCE = 4.0


@dataclass(frozen=True)
class MotionEstimate:
    """The motion the model is driven with: ``at(t)`` and ``velocity_at(t)``
    evaluate it anywhere (a harmonic estimate is periodic beyond the record;
    a spline extends its end pieces a little, for a channel lag).

    ``kind`` is "raw", "harmonic" or "smooth"; ``noise`` the RMS of what the
    estimate removed from the samples (m); ``frequency`` and ``harmonics`` the
    fundamental (Hz) and the number of harmonics of a harmonic estimate.
    """

    kind: str
    noise: float
    frequency: float | None = None
    harmonics: int = 0
    _position: Callable = field(default=None, repr=False)
    _velocity: Callable = field(default=None, repr=False)

    def at(self, t) -> np.ndarray:
        return self._position(np.asarray(t, dtype=float))

    def velocity_at(self, t) -> np.ndarray:
        return self._velocity(np.asarray(t, dtype=float))

    def describe(self) -> str:
        noise = f"{self.noise * 1e6:.3g} um RMS removed" if self.noise >= 1e-9 else "no noise to remove (under 1 nm)"
        if self.kind == "harmonic":
            return f"harmonic fit ({self.frequency:.6g} Hz, {self.harmonics} harmonic(s)), {noise}"
        if self.kind == "smooth":
            return f"zero-phase low-pass (cut-off {getattr(self, 'cutoff', float('nan')):.3g} Hz), {noise}"
        return "raw samples (natural cubic spline)"


def noise_level(displacement) -> float:
    """The channel's white-noise level (m, RMS) from the record's third
    differences (robustly, by their median absolute deviation): a smooth
    motion sampled well contributes almost nothing to them."""
    d3 = np.diff(np.asarray(displacement, dtype=float), 3)
    if d3.size < 8:
        return 0.0
    mad = float(np.median(np.abs(d3 - np.median(d3))))
    return 1.4826 * mad / math.sqrt(20.0)


def spectral_peak(time, displacement) -> float:
    """The displacement's fundamental frequency (Hz): the peak of its spectrum
    (evenly resampled, Hann window) refined by parabolic interpolation."""
    t = np.linspace(time[0], time[-1], max(len(time), 256))
    s = np.interp(t, time, displacement)
    s = s - s.mean()
    spectrum = np.abs(np.fft.rfft(s * np.hanning(len(s))))
    if len(spectrum) < 3 or not np.any(spectrum[1:] > 0):
        raise HydrogasError("the displacement does not move: no frequency in its spectrum")
    k = int(np.argmax(spectrum[1:])) + 1
    if 1 <= k < len(spectrum) - 1:
        a, b, c = spectrum[k - 1 : k + 2]
        den = a - 2 * b + c
        if den != 0:
            k = k + 0.5 * (a - c) / den
    return float(k / (t[-1] - t[0]) * (len(s) - 1) / len(s))


def _design(t, t0, f, k):
    w = 2 * math.pi * f * (t - t0)
    cols = [np.ones_like(t)]
    for n in range(1, k + 1):
        cols += [np.cos(n * w), np.sin(n * w)]
    return np.column_stack(cols)


def _harmonic_fit(t, s, t0, f, k, chunk: int = 200_000):
    """Least-squares coefficients (constant, then cos and sin of each harmonic)
    and the residual, by the normal equations (the harmonics are near orthogonal
    over a record), in chunks so that a long record needs no large matrix."""
    n = 2 * k + 1
    gram, rhs = np.zeros((n, n)), np.zeros(n)
    for i in range(0, len(t), chunk):
        a = _design(t[i : i + chunk], t0, f, k)
        gram += a.T @ a
        rhs += a.T @ s[i : i + chunk]
    try:
        coef = np.linalg.solve(gram, rhs)
    except np.linalg.LinAlgError:
        coef = np.linalg.lstsq(gram, rhs, rcond=None)[0]
    resid = np.concatenate([s[i : i + chunk] - _design(t[i : i + chunk], t0, f, k) @ coef
                            for i in range(0, len(t), chunk)])
    return coef, resid


def harmonic_estimate(time, displacement, frequency: float | None = None) -> MotionEstimate:
    """A least-squares sum of harmonics of the fundamental (see the module)."""
    from scipy.optimize import minimize_scalar

    t = np.asarray(time, dtype=float)
    s = np.asarray(displacement, dtype=float)
    t0 = float(t[0])
    duration = float(t[-1] - t[0])
    f0 = frequency or spectral_peak(t, s)
    nyquist = 0.5 * (len(t) - 1) / duration
    kmax = max(1, min(MAX_HARMONICS, int(0.8 * nyquist / f0)))
    if frequency is None:
        # The spectrum's bin is 1/duration wide: refine within half a bin.
        k3 = min(3, kmax)
        sse = lambda f: float(np.sum(_harmonic_fit(t, s, t0, f, k3)[1] ** 2))
        half = 0.5 / duration
        f0 = float(minimize_scalar(sse, bounds=(f0 - half, f0 + half), method="bounded",
                                   options={"xatol": 1e-9 * f0}).x)
    coef, resid = _harmonic_fit(t, s, t0, f0, kmax)
    dof = max(len(t) - (2 * kmax + 1), 1)
    sigma = math.sqrt(float(np.sum(resid**2)) / dof)
    threshold = SIGNIFICANCE * sigma * math.sqrt(2.0 / len(t))
    amplitudes = np.hypot(coef[1::2], coef[2::2])
    above = np.nonzero(amplitudes > threshold)[0]
    k = int(above[-1]) + 1 if above.size else 1
    coef, resid = _harmonic_fit(t, s, t0, f0, k)
    n = np.arange(1, k + 1)
    ca, sb = coef[1::2], coef[2::2]
    w = 2 * math.pi * f0

    def chunked(x, one):
        x = np.asarray(x, dtype=float)
        flat = x.reshape(-1)
        out = np.concatenate([one(flat[i : i + 100_000]) for i in range(0, max(len(flat), 1), 100_000)]) \
            if flat.size else flat.copy()
        return out.reshape(x.shape)

    def position(x):
        def one(part):
            ph = np.multiply.outer(part - t0, n * w)
            return coef[0] + np.cos(ph) @ ca + np.sin(ph) @ sb
        return chunked(x, one)

    def velocity(x):
        def one(part):
            ph = np.multiply.outer(part - t0, n * w)
            return (np.cos(ph) @ (sb * n * w)) - (np.sin(ph) @ (ca * n * w))
        return chunked(x, one)

    return MotionEstimate("harmonic", float(np.sqrt(np.mean(resid**2))), f0, k, position, velocity)


def smooth_estimate(time, displacement) -> MotionEstimate:
    """A zero-phase low-pass of the samples (an order-8 Butterworth run forward and
    back), its cut-off set by the record: 1.5 times the highest frequency at which
    the displacement's spectrum stands ten times above the channel's noise floor
    (`noise_level`); the velocity from a cubic spline through the smoothed samples."""
    from scipy.interpolate import CubicSpline
    from scipy.signal import butter, sosfiltfilt, welch

    t = np.asarray(time, dtype=float)
    s = np.asarray(displacement, dtype=float)
    dt = float(np.median(np.diff(t)))
    rate = 1.0 / dt
    uniform = np.max(np.abs(np.diff(t) - dt)) <= 0.01 * dt
    grid = t if uniform else t[0] + dt * np.arange(int(np.floor((t[-1] - t[0]) / dt)) + 1)
    y = s if uniform else np.interp(grid, t, s)
    sigma = noise_level(y)
    f, psd = welch(y - np.linspace(y[0], y[-1], len(y)), fs=rate, nperseg=min(len(y), int(4 * rate)))
    floor = 2.0 * sigma**2 / rate
    above = np.nonzero(psd[1:] > 10.0 * floor)[0]
    top = float(f[1:][above[-1]]) if above.size and floor > 0 else 0.45 * rate
    cutoff = min(1.5 * max(top, f[1]), 0.45 * rate)
    if cutoff >= 0.45 * rate or len(y) < 64:
        smoothed = y
    else:
        sos = butter(8, cutoff, fs=rate, output="sos")
        smoothed = sosfiltfilt(sos, y, padlen=min(len(y) - 1, int(3 * rate / cutoff) * 3))
    spline = CubicSpline(grid, smoothed, bc_type="natural")
    est = MotionEstimate("smooth", float(np.sqrt(np.mean((s - spline(t)) ** 2))), None, 0, spline, spline.derivative())
    object.__setattr__(est, "cutoff", cutoff)
    return est


def raw_estimate(time, displacement) -> MotionEstimate:
    """The samples themselves, as the core drives them (a natural cubic spline)."""
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(np.asarray(time, dtype=float), np.asarray(displacement, dtype=float), bc_type="natural")
    return MotionEstimate("raw", 0.0, None, 0, spline, spline.derivative())


def is_periodic(time, displacement, estimate: MotionEstimate | None = None) -> bool:
    """Whether a harmonic fit leaves no more than the channel's own noise."""
    est = estimate or harmonic_estimate(time, displacement)
    floor = noise_level(displacement)
    return est.noise <= 1.5 * floor + 1e-6 * float(np.ptp(displacement))


def estimate_motion(time, displacement, motion: str = "auto", frequency: float | None = None) -> MotionEstimate:
    """The motion estimate of ``motion`` ("auto", "raw", "harmonic", "smooth")."""
    if motion not in MOTIONS:
        raise HydrogasError(f"motion: {motion!r} is not one of {', '.join(MOTIONS)}")
    t = np.asarray(time, dtype=float)
    s = np.asarray(displacement, dtype=float)
    if not np.ptp(s) > 0:
        raise HydrogasError("the displacement is constant: the record holds no motion to drive the model with")
    if motion == "raw":
        return raw_estimate(t, s)
    if motion == "smooth":
        return smooth_estimate(t, s)
    harmonic = harmonic_estimate(t, s, frequency)
    if motion == "harmonic" or is_periodic(t, s, harmonic):
        return harmonic
    return smooth_estimate(t, s)


__all__ = ["MOTIONS", "MotionEstimate", "estimate_motion", "harmonic_estimate", "is_periodic", "noise_level",
           "raw_estimate", "smooth_estimate", "spectral_peak"]
