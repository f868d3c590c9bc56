"""Roads as Python objects, each turned into the core's road dict (SI), and the
command line's short forms (docs/vehicle.md section 5).

>>> from hydrogas import road
>>> road.Sine("20 mm", "4 m").to_spec()
{'kind': 'sine', 'amplitude': 0.02, 'wavelength': 4.0}
>>> road.parse("iso8608:D", seed=3).to_spec(length=1000.0)["class"]
'D'
"""

from __future__ import annotations

import csv
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import ExcitationError, ParameterError
from ..parameters import utf8_text
from ..quantities import to_si

#: ISO 8608's classes by the geometric mean of their band of G_d(n0) (m^3), n0 = 0.1 cycles/m:
#: class A 16e-6 m^3, and each class four times the one before.
ISO8608_CLASSES = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}
N0 = 0.1
#: The band the profile is generated over (cycles/m): ISO 8608's 0.011-2.83.
N_MIN, N_MAX = 0.011, 2.83


def _si(value, unit: str, what: str) -> float:
    try:
        return to_si(value, unit, what)
    except ParameterError as exc:
        raise ExcitationError(str(exc)) from None


def _positive(value, unit: str, what: str) -> float:
    v = _si(value, unit, what)
    if not v > 0:
        raise ExcitationError(f"{what}: must be positive, got {value!r}")
    return v


def _finite(value, unit: str, what: str) -> float:
    return _si(value, unit, what)


class Road:
    """Base class: a road gives the core its dict with `to_spec`."""

    kind = ""

    def to_spec(self, length: float | None = None) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def label(self) -> str:
        return self.kind

    def check_reach(self, reach: float) -> None:
        """Fails (`ExcitationError`) where the road has nothing for a run whose front station
        covers 0 to ``reach`` (m): an obstacle past it, a profile that ends before it."""

    def elevation(self, distance) -> np.ndarray:
        """The road's elevation (m) at ``distance`` (m), computed by the core's own road."""
        from .. import _core

        d = np.ascontiguousarray(distance, dtype=float)
        return np.asarray(_core.road_profile(self.to_spec(length=float(np.max(d)) + 1.0), d)["h"])


@dataclass(frozen=True)
class Sine(Road):
    """A sine road of ``amplitude`` and ``wavelength``; at speed v the frequency is v / wavelength."""

    amplitude: float
    wavelength: float
    kind = "sine"

    def __post_init__(self):
        object.__setattr__(self, "amplitude", _positive(self.amplitude, "m", "road amplitude"))
        object.__setattr__(self, "wavelength", _positive(self.wavelength, "m", "road wavelength"))

    def to_spec(self, length=None):
        return {"kind": "sine", "amplitude": self.amplitude, "wavelength": self.wavelength}

    def label(self):
        return f"sine {self.amplitude * 1e3:g} mm / {self.wavelength:g} m"


@dataclass(frozen=True)
class ISO8608(Road):
    """An ISO 8608 random road: class ``"A"``..``"H"`` (or ``gd0``, G_d(n0) in m^3),
    generated from ``seed`` over the band ``n_min``..``n_max`` cycles/m. The same seed
    gives the same profile. ``length`` (m) is set by the run when not given."""

    road_class: str | None = "D"
    seed: int = 0
    gd0: float | None = None
    n_min: float = N_MIN
    n_max: float = N_MAX
    length: float | None = None
    kind = "iso8608"

    def __post_init__(self):
        if self.gd0 is None:
            c = str(self.road_class).strip().upper() if self.road_class is not None else ""
            if c not in ISO8608_CLASSES:
                raise ExcitationError(f"road class {self.road_class!r}: unknown (ISO 8608 classes are A to H)")
            object.__setattr__(self, "road_class", c)
        else:
            object.__setattr__(self, "gd0", _positive(self.gd0, "m^3", "road gd0"))
            object.__setattr__(self, "road_class", None)
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ExcitationError(f"road seed: must be a whole number of at least 0, got {self.seed!r}")
        lo, hi = _positive(self.n_min, "1/m", "road n_min"), _positive(self.n_max, "1/m", "road n_max")
        if not lo < hi:
            raise ExcitationError(f"road band: n_min ({lo:g}) must lie below n_max ({hi:g}) cycles/m")
        object.__setattr__(self, "n_min", lo)
        object.__setattr__(self, "n_max", hi)
        if self.length is not None:
            object.__setattr__(self, "length", _positive(self.length, "m", "road length"))

    @property
    def g_d0(self) -> float:
        """G_d(n0) (m^3) of the class (its geometric mean) or as given."""
        return self.gd0 if self.gd0 is not None else ISO8608_CLASSES[self.road_class]

    def psd(self, n) -> np.ndarray:
        """The one-sided displacement PSD G_d(n) = G_d(n0) (n / n0)^-2 (m^3), n in cycles/m."""
        return self.g_d0 * (np.asarray(n, dtype=float) / N0) ** -2.0

    def with_seed(self, seed: int) -> "ISO8608":
        return ISO8608(self.road_class, seed, self.gd0, self.n_min, self.n_max, self.length)

    def to_spec(self, length=None):
        total = self.length if self.length is not None else length
        if total is None:
            raise ExcitationError("road length: an ISO 8608 road needs its length (the run sets it)")
        spec = {"kind": "iso8608", "seed": int(self.seed), "n_min": self.n_min, "n_max": self.n_max, "length": float(total)}
        if self.road_class is not None:
            spec["class"] = self.road_class
        else:
            spec["gd0"] = self.g_d0
        return spec

    def label(self):
        what = f"class {self.road_class}" if self.road_class else f"G_d(n0) {self.g_d0:g} m^3"
        return f"ISO 8608 {what}, seed {self.seed}"


@dataclass(frozen=True)
class _Obstacle(Road):
    height: float = 0.1
    length: float = 0.5
    start: float = 5.0

    def __post_init__(self):
        object.__setattr__(self, "height", _positive(self.height, "m", f"{self.kind} height"))
        object.__setattr__(self, "length", _positive(self.length, "m", f"{self.kind} length"))
        object.__setattr__(self, "start", _finite(self.start, "m", f"{self.kind} start"))
        if self.start < 0:
            raise ExcitationError(f"{self.kind} start: must not be negative, got {self.start:g} m")

    def to_spec(self, length=None):
        return {"kind": self.kind, "height": self.height, "length": self.length, "start": self.start}

    def check_reach(self, reach):
        if self.start >= reach:
            raise ExcitationError(f"{self.kind} start: {self.start:g} m is past the run, whose front station stops at {reach:.4g} m; "
                                  "start it sooner or ride further")

    def label(self):
        return f"{self.kind} {self.height * 1e3:g} mm over {self.length:g} m at {self.start:g} m"


@dataclass(frozen=True)
class Bump(_Obstacle):
    """A half-sine bump of ``height`` over ``length``, starting ``start`` metres in."""

    kind = "bump"


@dataclass(frozen=True)
class Pothole(_Obstacle):
    """A half-sine hollow of depth ``height`` over ``length``, starting ``start`` metres in."""

    kind = "pothole"


@dataclass(frozen=True)
class Ramp(_Obstacle):
    """A straight rise of ``height`` over ``length`` from ``start``, level after."""

    kind = "ramp"


@dataclass(frozen=True)
class Step(Road):
    """A sheer step of ``height`` at ``start`` (m)."""

    height: float = 0.05
    start: float = 5.0
    kind = "step"

    def __post_init__(self):
        h = _finite(self.height, "m", "step height")
        if h == 0:
            raise ExcitationError("step height: must not be zero")
        object.__setattr__(self, "height", h)
        object.__setattr__(self, "start", _finite(self.start, "m", "step start"))
        if self.start < 0:
            raise ExcitationError(f"step start: must not be negative, got {self.start:g} m")

    def to_spec(self, length=None):
        return {"kind": "step", "height": self.height, "start": self.start}

    def label(self):
        return f"step {self.height * 1e3:g} mm at {self.start:g} m"


@dataclass(frozen=True)
class Profile(Road):
    """A measured profile: ``distance`` and ``elevation`` (m), any sampling (the core
    interpolates it with a cubic spline)."""

    distance: np.ndarray = field(default_factory=lambda: np.zeros(0))
    elevation: np.ndarray = field(default_factory=lambda: np.zeros(0))
    source: str = ""
    kind = "profile"

    def __post_init__(self):
        d = np.asarray(self.distance, dtype=float)
        z = np.asarray(self.elevation, dtype=float)
        where = self.source or "profile"
        if d.ndim != 1 or z.shape != d.shape or len(d) < 4:
            raise ExcitationError(f"{where}: a profile needs matching distance and elevation columns of at least 4 points")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(z))):
            raise ExcitationError(f"{where}: a distance or elevation is not a finite number")
        if np.any(np.diff(d) <= 0):
            i = int(np.argmax(np.diff(d) <= 0)) + 1
            raise ExcitationError(f"{where}: distance must increase (its point {i + 1} of {len(d)}, at {d[i]:g} m, does not)")
        object.__setattr__(self, "distance", d)
        object.__setattr__(self, "elevation", z)
        self._check_spline()  # once, by the profile's own data, not again for every run on it

    @classmethod
    def from_csv(cls, path, distance: "str | int" = 0, elevation: "str | int" = 1,
                 units: "str | Mapping[str, str] | None" = None) -> "Profile":
        """A profile from a CSV file: ``distance`` and ``elevation`` name (or number, 0-based)
        the columns; ``units`` gives their units (``{"distance": "ft", "elevation": "mm"}``,
        or one string for both), else a header such as ``"x [mm]"`` does, else SI."""
        p = Path(path)
        try:
            raw = p.read_bytes()
        except OSError as exc:
            raise ExcitationError(f"profile '{path}': cannot read it ({exc.strerror})") from None
        text = utf8_text(raw, f"profile '{path}'", "a profile is a CSV text file", ExcitationError)
        rows = [r for r in csv.reader(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))]
        if not rows:
            raise ExcitationError(f"profile '{path}': the file is empty")
        header = None
        try:
            [float(v) for v in rows[0][:2]]
        except ValueError:
            header, rows = [h.strip() for h in rows[0]], rows[1:]
        if isinstance(units, str):
            units = {"distance": units, "elevation": units}
        units = dict(units or {})
        for key in units:
            if key not in ("distance", "elevation"):
                raise ExcitationError(f"profile '{path}': units: unknown column '{key}' (give 'distance' and 'elevation')")

        def column(which: str, key) -> tuple[int, str]:
            if isinstance(key, (int, np.integer)):
                index = int(key)
            else:
                names = [re.sub(r"\s*[\[(].*$", "", h).strip() for h in header or []]
                if key not in names and key not in (header or []):
                    raise ExcitationError(f"profile '{path}': no column {key!r} (columns: {', '.join(header or []) or 'none, no header'})")
                index = names.index(key) if key in names else header.index(key)
            if header is not None and index >= len(header):
                raise ExcitationError(f"profile '{path}': no column {index} for {which}")
            unit = units.get(which)
            if unit is None and header is not None:
                m = re.search(r"[\[(]([^\])]+)[\])]", header[index])
                unit = m.group(1).strip() if m else None
            return index, unit or "m"

        (i_d, u_d), (i_z, u_z) = column("distance", distance), column("elevation", elevation)
        scale = {}
        for which, unit in (("distance", u_d), ("elevation", u_z)):
            scale[which] = _si(f"1 {unit}", "m", f"profile '{path}' {which} unit")
        d, z = [], []
        for number, row in enumerate(rows, start=2 if header else 1):
            try:
                d.append(float(row[i_d]) * scale["distance"])
                z.append(float(row[i_z]) * scale["elevation"])
            except (ValueError, IndexError):
                raise ExcitationError(f"profile '{path}': line {number}: not two numbers in columns {i_d} and {i_z}") from None
        return cls(np.array(d), np.array(z), source=f"profile '{path}'")

    def to_spec(self, length=None):
        return {"kind": "profile", "distance": self.distance.tolist(), "elevation": self.elevation.tolist()}

    def check_reach(self, reach):
        end = float(self.distance[-1])
        if end < reach:
            raise ExcitationError(f"{self.source or 'profile'}: it ends at {end:.4g} m, and the run's front station goes on to {reach:.4g} m; "
                                  "ride a shorter distance or give a longer profile")

    def _check_spline(self) -> None:
        """Warns where the core's spline swings well outside the points around it: points too
        far apart for the road's changes, so that the road between them is the spline's, not the data's."""
        d, z = self.distance, self.elevation
        between = (d[:-1, None] + np.array([0.25, 0.5, 0.75]) * np.diff(d)[:, None]).ravel()
        from .. import _core

        h = np.asarray(_core.road_profile(self.to_spec(), between)["h"])  # `elevation` is the data here
        lo = np.minimum(z[:-1], z[1:]).repeat(3)
        hi = np.maximum(z[:-1], z[1:]).repeat(3)
        span = max(float(np.ptp(z)), 1e-3)
        out = np.maximum(lo - h, h - hi)
        k = int(np.argmax(out))
        if out[k] > 0.1 * span:
            warnings.warn(f"{self.source or 'profile'}: between its points at {d[k // 3]:.4g} and {d[k // 3 + 1]:.4g} m the road's "
                          f"spline reaches {h[k]:.4g} m, {out[k]:.3g} m outside them: the points are too far apart for the "
                          "road's changes (sample it finer)", stacklevel=4)  # past __init__ to its caller

    def label(self):
        where = self.source if (self.source or "").startswith("profile") else f"profile {self.source or ''}"
        return f"{where} ({len(self.distance)} points, {self.distance[-1] - self.distance[0]:g} m)".replace("  ", " ")


_FORMS = {
    "iso8608": "iso8608:CLASS (A to H)",
    "sine": "sine:AMPLITUDE:WAVELENGTH",
    "bump": "bump:HEIGHT:LENGTH[:START]",
    "pothole": "pothole:DEPTH:LENGTH[:START]",
    "ramp": "ramp:HEIGHT:LENGTH[:START]",
    "step": "step:HEIGHT[:START]",
    "profile": "profile:FILE.csv",
}


def parse(text: str, seed: int | None = None) -> Road:
    """A road from the command line's form: ``iso8608:D``, ``sine:20mm:4m``,
    ``bump:0.1m:0.5m``, ``pothole:80mm:0.6m:10m``, ``step:50mm``, ``ramp:0.1m:2m``,
    ``profile:FILE.csv``. ``seed`` is the ISO 8608 road's (default 0)."""
    if isinstance(text, Road):
        return text
    kind, _, rest = str(text).strip().partition(":")
    kind = kind.strip().lower()
    forms = "; ".join(_FORMS.values())
    if kind not in _FORMS:
        raise ExcitationError(f"road {text!r}: unknown kind {kind!r} (forms: {forms})")
    if kind == "profile":
        if not rest:
            raise ExcitationError(f"road {text!r}: expected {_FORMS['profile']}")
        return Profile.from_csv(rest)
    parts = [p.strip() for p in rest.split(":")] if rest else []
    expect = {"iso8608": (1, 1), "sine": (2, 2), "bump": (2, 3), "pothole": (2, 3), "ramp": (2, 3), "step": (1, 2)}[kind]
    if not expect[0] <= len(parts) <= expect[1] or any(not p for p in parts):
        raise ExcitationError(f"road {text!r}: expected {_FORMS[kind]}")
    if kind == "iso8608":
        return ISO8608(parts[0], seed=0 if seed is None else seed)
    if kind == "sine":
        return Sine(parts[0], parts[1])
    if kind == "step":
        return Step(*parts)
    return {"bump": Bump, "pothole": Pothole, "ramp": Ramp}[kind](*parts)


__all__ = ["ISO8608", "ISO8608_CLASSES", "Bump", "Pothole", "Profile", "Ramp", "Road", "Sine", "Step", "parse"]
