"""A random-road drive for a rig, made independently of hydrogas: the road of
ISO 8608 class D (displacement PSD G_d(n) = G_d(n0) (n / n0)^-2, n0 = 0.1
cycle/m, G_d(n0) = 1024e-6 m^3, the class's geometric mean) at a vehicle speed,
as a sum of harmonics with random phases over a rig's band, scaled to a
stroke, and faded in over its first second (raised cosine) so that the unit
starts at rest at mid-stroke, as the model does.

Each harmonic k at f_k = k / T (T the drive's length) has the amplitude
sqrt(2 G(f_k) df), G(f) = G_d(f / v) / v the PSD in time at speed v.
"""

import math

import numpy as np

GD_N0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6}
N0 = 0.1


def iso8608_harmonics(duration, speed, road_class="D", band=(0.5, 8.0), seed=0):
    df = 1.0 / duration
    f = np.arange(math.ceil(band[0] / df), math.floor(band[1] / df) + 1) * df
    n = f / speed
    G = GD_N0[road_class] * (n / N0) ** -2.0 / speed
    a = np.sqrt(2.0 * G * df)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, len(f))
    return f, a, phase


class Drive:
    """The drive s(t) = fade(t) * h(t) - h0 * fade(t) and its first two derivatives as scalar callables."""

    def __init__(self, duration, speed, road_class="D", stroke=0.025, band=(0.5, 8.0), fade=1.0, seed=0):
        f, a, phase = iso8608_harmonics(duration, speed, road_class, band, seed)
        self.w, self.phase, self.fade = 2.0 * math.pi * f, phase, fade
        self.a = a
        t = np.linspace(0.0, duration, int(duration * 200) + 1)
        self.a = a * stroke / np.max(np.abs(self._s(t)))   # the peak travel is the stroke given
        self.h0 = float(self._h(0.0, 0)[0])

    def _h(self, t, k):
        ph = np.multiply.outer(np.atleast_1d(t), self.w) + self.phase
        if k == 0:
            return np.sin(ph) @ self.a
        if k == 1:
            return np.cos(ph) @ (self.a * self.w)
        return -np.sin(ph) @ (self.a * self.w**2)

    def _g(self, t, k):
        """The fade-in: 0 to 1 over [0, fade] as (1 - cos(pi t / fade)) / 2, and its derivatives."""
        t = np.atleast_1d(t)
        c = math.pi / self.fade
        inside = t < self.fade
        if k == 0:
            return np.where(inside, 0.5 * (1 - np.cos(c * t)), 1.0)
        if k == 1:
            return np.where(inside, 0.5 * c * np.sin(c * t), 0.0)
        return np.where(inside, 0.5 * c * c * np.cos(c * t), 0.0)

    def _s(self, t, k=0):
        h0 = self._h(0.0, 0)[0]
        hk = [self._h(t, j) - (h0 if j == 0 else 0.0) for j in range(k + 1)]
        gk = [self._g(t, j) for j in range(k + 1)]
        if k == 0:
            return gk[0] * hk[0]
        if k == 1:
            return gk[1] * hk[0] + gk[0] * hk[1]
        return gk[2] * hk[0] + 2 * gk[1] * hk[1] + gk[0] * hk[2]

    def _scalar(self, t):
        """(s, ds/dt, d2s/dt2) at one time, the last time's kept (the integrator asks twice)."""
        if getattr(self, "_last", (None,))[0] == t:
            return self._last[1]
        if t < self.fade:
            out = tuple(float(self._s(t, k)[0]) for k in range(3))
        else:
            ph = self.w * t + self.phase
            sn, cs = np.sin(ph), np.cos(ph)
            aw = self.a * self.w
            out = (float(sn @ self.a) - self.h0, float(cs @ aw), -float(sn @ (aw * self.w)))
        self._last = (t, out)
        return out


    def position(self, t):
        return self._scalar(float(t))[0]

    def velocity(self, t):
        return self._scalar(float(t))[1]

    def acceleration(self, t):
        return self._scalar(float(t))[2]

    def sampled(self, t):
        return self._s(np.asarray(t, dtype=float), 0), self._s(np.asarray(t, dtype=float), 1)
