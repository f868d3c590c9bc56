"""ISO 2631-1:1997 whole-body vibration: the frequency weightings and the measures
read off a weighted acceleration (docs/vehicle.md section 6).

Each weighting is the product of the standard's analogue filters (its Annex A;
the same constants are restated in ISO 8041's table of weightings):

- band limiting, a 2nd-order Butterworth high-pass at ``f1`` and low-pass at ``f2``
  (``Q1 = Q2 = 1/sqrt(2)``):
  ``H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)``, ``H_l = w2^2 / (s^2 + w2 s / Q2 + w2^2)``;
- the acceleration-velocity transition
  ``H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)``;
- the upward step
  ``H_s = (1 + s / (Q5 w5) + s^2 / w5^2) / (1 + s / (Q6 w6) + s^2 / w6^2) * (w5 / w6)^2``,

with ``w_i = 2 pi f_i`` and ``s = j w``; an infinite ``f_i`` drops its term. The
weighting is applied in the frequency domain, multiplying the spectrum of the
(zero-padded) signal by the complex analogue response, which keeps the filters'
phase (so that the running r.m.s., the crest factor and the VDV see the waveform
the standard's filters give) without the frequency warping of a bilinear transform.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import HydrogasError

INF = math.inf


@dataclass(frozen=True)
class Weighting:
    """The constants of one ISO 2631-1 weighting (Hz; ``inf`` where a term is absent)."""

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = INF
    q5: float = 1.0
    f6: float = INF
    q6: float = 1.0
    description: str = ""


#: ISO 2631-1:1997 Annex A, Table A.2 (the weightings the ride uses and W_d beside them).
WEIGHTINGS = {
    "Wk": Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, "vertical, seat surface (z)"),
    "Wd": Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, description="horizontal, seat surface (x, y)"),
    "We": Weighting("We", 0.4, 100.0, 1.0, 1.0, 0.63, description="rotational, seat surface (roll, pitch, yaw)"),
}
Q_BAND = 1.0 / math.sqrt(2.0)

#: Multiplying factors of ISO 2631-1 section 8.2 for the seated person's supporting surface
#: (comfort): the translations count whole; a rotation in rad/s^2 counts k metres a radian.
K_FACTORS = {"z": 1.0, "x": 1.0, "y": 1.0, "roll": 0.63, "pitch": 0.40, "yaw": 0.20}

#: ISO 2631-1 Annex C.2.3: likely reactions to the overall weighted r.m.s. in public
#: transport, as the standard gives them (overlapping ranges, m/s^2).
COMFORT_REACTIONS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, INF, "extremely uncomfortable"),
)


def _weighting(name: str) -> Weighting:
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise HydrogasError(f"weighting {name!r}: unknown (known: {', '.join(WEIGHTINGS)})") from None


def response(name: str, frequency) -> np.ndarray:
    """The complex analogue response ``H(j 2 pi f)`` of weighting ``name`` at ``frequency`` (Hz)."""
    w = _weighting(name)
    f = np.asarray(frequency, dtype=float)
    s = 2j * np.pi * f
    w1, w2 = 2 * np.pi * w.f1, 2 * np.pi * w.f2
    h = s**2 / (s**2 + w1 * s / Q_BAND + w1**2)
    h = h * w2**2 / (s**2 + w2 * s / Q_BAND + w2**2)
    if math.isfinite(w.f4):
        w4 = 2 * np.pi * w.f4
        num = 1 + s / (2 * np.pi * w.f3) if math.isfinite(w.f3) else 1.0
        h = h * num / (1 + s / (w.q4 * w4) + (s / w4) ** 2)
    if math.isfinite(w.f5) and math.isfinite(w.f6):
        w5, w6 = 2 * np.pi * w.f5, 2 * np.pi * w.f6
        h = h * (1 + s / (w.q5 * w5) + (s / w5) ** 2) / (1 + s / (w.q6 * w6) + (s / w6) ** 2) * (w5 / w6) ** 2
    return h


def magnitude(name: str, frequency) -> np.ndarray:
    """``|H|``: the weighting factor at ``frequency`` (the standard tabulates it x 1000)."""
    return np.abs(response(name, frequency))


def weight(signal, sample_rate: float, name: str, pad: float = 10.0) -> np.ndarray:
    """``signal`` (evenly sampled at ``sample_rate`` Hz) through weighting ``name``.

    The record is padded with ``pad`` seconds of zeros (at least its own length
    is not needed: the filters' memory is a few seconds, set by the 0.4 Hz
    high-pass) so that the circular convolution of the FFT does not wrap the
    end of the record onto its start.
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise HydrogasError("signal: must be a 1-d array of at least 2 samples")
    if not (sample_rate > 0 and math.isfinite(sample_rate)):
        raise HydrogasError(f"sample_rate: must be positive, got {sample_rate!r}")
    n = len(x) + int(math.ceil(pad * sample_rate))
    n = 1 << (n - 1).bit_length()
    spectrum = np.fft.rfft(x, n)
    f = np.fft.rfftfreq(n, 1.0 / sample_rate)
    return np.fft.irfft(spectrum * response(name, f), n)[: len(x)]


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def running_rms(weighted, sample_rate: float, tau: float = 1.0) -> np.ndarray:
    """The running r.m.s. with linear integration over the last ``tau`` seconds
    (ISO 2631-1 eq. 2; over the first ``tau`` the window is what there is)."""
    x = np.asarray(weighted, dtype=float)
    m = max(1, int(round(tau * sample_rate)))
    c = np.concatenate(([0.0], np.cumsum(x * x)))
    i = np.arange(1, len(x) + 1)
    lo = np.maximum(i - m, 0)
    return np.sqrt((c[i] - c[lo]) / (i - lo))


def mtvv(weighted, sample_rate: float, tau: float = 1.0) -> float:
    """Maximum transient vibration value: the largest running r.m.s. over full
    ``tau`` windows (the whole record if it is shorter)."""
    r = running_rms(weighted, sample_rate, tau)
    m = int(round(tau * sample_rate))
    return float(np.max(r[m - 1:] if len(r) >= m else r))


def vdv(weighted, sample_rate: float) -> float:
    """Fourth-power vibration dose value, ``(int a_w^4 dt)^(1/4)`` (m s^-1.75)."""
    x = np.asarray(weighted, dtype=float)
    return float((np.sum(x**4) / sample_rate) ** 0.25)


def crest_factor(weighted) -> float:
    """Peak over r.m.s. of the weighted signal (the standard's basic method holds below 9)."""
    r = rms(weighted)
    return float(np.max(np.abs(weighted)) / r) if r > 0 else math.nan


def comfort_reaction(a_w: float) -> str:
    """ISO 2631-1 Annex C's reactions whose ranges hold ``a_w`` (m/s^2), joined by ' / '."""
    if not math.isfinite(a_w):
        return "unknown"
    return " / ".join(label for lo, hi, label in COMFORT_REACTIONS if lo <= a_w < hi) or COMFORT_REACTIONS[-1][2]


def measures(acceleration, sample_rate: float, name: str = "Wk", prefix: str = "") -> dict[str, float]:
    """Weighted r.m.s., MTVV (1 s), crest factor and VDV of one acceleration record."""
    aw = weight(acceleration, sample_rate, name)
    return {
        f"{prefix}weighted_rms": rms(aw),
        f"{prefix}mtvv": mtvv(aw, sample_rate),
        f"{prefix}crest_factor": crest_factor(aw),
        f"{prefix}vdv": vdv(aw, sample_rate),
        f"{prefix}unweighted_rms": rms(acceleration),
    }


__all__ = ["COMFORT_REACTIONS", "K_FACTORS", "WEIGHTINGS", "Weighting", "comfort_reaction", "crest_factor",
           "magnitude", "measures", "mtvv", "response", "rms", "running_rms", "vdv", "weight"]
