"""The ride's figures (docs/vehicle.md section 6 and 7): seat acceleration and its PSD
under the ISO 2631-1 weighting, wheel-travel and tyre-force histograms, each unit's
force-travel loop, the paper's Fig. 1 through the arm, and the ride-limit curve."""

from __future__ import annotations

import numpy as np

from ..plotting import _pyplot
from . import iso2631
from .absorbed_power import LIMIT_W
from .result import RideResult


def _stations(result: RideResult) -> list[str]:
    return [s["name"] for s in result.vehicle.spec["stations"]]


def plot_seat(result: RideResult):
    """Seat acceleration against time (raw and W_k-weighted) and its PSD with W_k drawn over it."""
    from scipy import signal

    plt = _pyplot()
    fs = result.sample_rate
    t, a = result.data["time"], result.data["seat_acc"]
    aw = iso2631.weight(a, fs, "Wk")
    fig, (ax, ap) = plt.subplots(1, 2, figsize=(14, 4.6), constrained_layout=True)
    ax.plot(t, a, lw=0.6, color="0.55", label="seat acceleration")
    ax.plot(t, aw, lw=0.8, color="C0", label=f"W_k weighted (r.m.s. {iso2631.rms(aw):.3g} m/s^2)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("vertical acceleration [m/s^2]")
    ax.set_title("Driver's seat, vertical")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    nper = int(min(len(a), max(256, 2 ** int(np.log2(max(fs * 20, 256))))))
    f, p = signal.welch(a, fs=fs, nperseg=nper)
    keep = f > 0
    ap.loglog(f[keep], p[keep], lw=1.0, color="0.4", label="PSD of the seat acceleration")
    ap.loglog(f[keep], p[keep] * iso2631.magnitude("Wk", f[keep]) ** 2, lw=1.0, color="C0", label="the same, W_k weighted")
    ap.set_xlabel("frequency [Hz]")
    ap.set_ylabel("PSD [(m/s^2)^2/Hz]")
    ap.grid(alpha=0.3, which="both")
    aw_ax = ap.twinx()
    ff = np.logspace(np.log10(max(f[keep][0], 0.05)), np.log10(fs / 2), 300)
    aw_ax.semilogx(ff, iso2631.magnitude("Wk", ff), "k--", lw=1.0, label="W_k (ISO 2631-1)")
    aw_ax.set_ylabel("weighting factor W_k")
    aw_ax.set_ylim(0, 1.2)
    lines = ap.get_legend_handles_labels()
    more = aw_ax.get_legend_handles_labels()
    ap.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8, loc="lower left")
    ap.set_title("Spectrum and the ISO 2631-1 weighting")
    return fig


def plot_histograms(result: RideResult):
    """Wheel travel and tyre force of every station, as histograms."""
    plt = _pyplot()
    fig, (aw, at) = plt.subplots(1, 2, figsize=(14, 4.6), constrained_layout=True)
    for i, name in enumerate(_stations(result)):
        aw.hist(result.data[f"wheel_travel_{i}"] * 1e3, bins=60, histtype="step", lw=1.1, label=f"station {name}")
        at.hist(result.data[f"tyre_force_{i}"] / 1e3, bins=60, histtype="step", lw=1.1, label=f"station {name}")
    aw.set_xlabel("wheel travel [mm] (bump +)")
    at.set_xlabel("tyre force [kN] (0: the wheel is off the ground)")
    for ax in (aw, at):
        ax.set_ylabel("samples")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")  # a fixed place: "best" searches every sample
    aw.set_title("Working space")
    at.set_title("Road holding")
    return fig


def plot_unit_loops(result: RideResult):
    """Each unit's force against its displacement over the run."""
    plt = _pyplot()
    n = result.n_stations
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.8 * cols, 3.8 * rows), constrained_layout=True, squeeze=False)
    for i, name in enumerate(_stations(result)):
        ax = axes[i // cols][i % cols]
        ax.plot(result.data[f"unit_s_{i}"] * 1e3, result.data[f"unit_force_{i}"] / 1e3, lw=0.5)
        ax.set_title(f"station {name}")
        ax.set_xlabel("unit displacement [mm] (extension +)")
        ax.set_ylabel("unit force [kN] (tension +)")
        ax.grid(alpha=0.3)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    fig.suptitle("Each unit's force against its travel on the road")
    return fig


def fig1_curves(vehicle, i: int = 0, n: int = 161):
    """Static wheel force against wheel travel of station ``i`` for its unit and for the
    torsion bar of the same static load and rate (docs/vehicle.md section 3.3):
    ``(travel, unit_wheel_force, bar_wheel_force)``, N, compression (upward on the hull) positive."""
    unit = vehicle.units[i]
    static = vehicle.static_state()["stations"][i]
    s0 = float(static["unit_s"])
    st = vehicle.spec["stations"][i]
    lo = -st["rebound_stop"]["travel"] if "rebound_stop" in st else -0.15
    hi = st["bump_stop"]["travel"] if "bump_stop" in st else 0.15
    arm = vehicle.arm(i)
    if arm is not None:
        a, b = arm.travel_range()
        lo, hi = max(lo, a), min(hi, b)
    def unit_travel(w):
        return arm.displacement(w, s0) if arm is not None else s0 - w

    # Within the unit's own stroke too: a heavy hull may sit nearer its end than the stops are.
    s_min, s_max = unit.stroke()
    margin = 1e-6 * (s_max - s_min)
    dense = np.linspace(lo, hi, 8 * n)
    s_dense = unit_travel(dense)
    inside = dense[(s_dense > s_min + margin) & (s_dense < s_max - margin)]
    w = np.linspace(inside.min(), inside.max(), n)
    s = unit_travel(w)
    mr = vehicle.motion_ratio(i, w)
    h = 1e-5
    f0 = float(unit.static_force(s0))
    k0 = float((unit.static_force(s0 + h) - unit.static_force(s0 - h)) / (2 * h))
    return w, unit.static_force(s) * mr, (f0 + k0 * (s - s0)) * mr


def plot_fig1(result: RideResult, i: int = 0, bar: RideResult | None = None):
    """The paper's Fig. 1 through the arm: wheel force against wheel travel of one station,
    the unit's static curve beside a torsion bar's of the same static load, and the run's loop."""
    plt = _pyplot()
    vehicle = result.vehicle if result.vehicle.suspension == "unit" else result.vehicle.with_suspension("unit")
    w, fu, fb = fig1_curves(vehicle, i)
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    ax.plot(w * 1e3, fu / 1e3, "C0", lw=2.2, zorder=3, label="hydro-gas unit, static")
    ax.plot(w * 1e3, fb / 1e3, "C3", lw=2.2, ls="--", zorder=3, label="torsion bar of the same static load and rate")
    d = result.data
    ax.plot(d[f"wheel_travel_{i}"] * 1e3, d[f"unit_force_{i}"] * d[f"motion_ratio_{i}"] / 1e3, color="C0", lw=0.3,
            alpha=0.35, zorder=1, label=f"{result.vehicle.suspension} on the road")
    if bar is not None:
        ax.plot(bar.data[f"wheel_travel_{i}"] * 1e3, bar.data[f"unit_force_{i}"] * bar.data[f"motion_ratio_{i}"] / 1e3,
                color="C3", lw=0.3, alpha=0.35, zorder=1, label="torsion bar on the road")
    name = vehicle.spec["stations"][i]["name"]
    ax.set_xlabel("wheel travel [mm] (bump +)")
    ax.set_ylabel("wheel force [kN] (unit force x motion ratio, up on the hull +)")
    ax.set_title(f"Wheel force against wheel travel, station {name} (the paper's Fig. 1 through the arm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")  # the curves rise to the right
    return fig


def plot_ride_limit(limit):
    """Absorbed power and seat weighted r.m.s. against speed, one curve a class; the 6 W line
    and each class's ride-limited speed."""
    plt = _pyplot()
    fig, (ap, ar) = plt.subplots(1, 2, figsize=(14, 5), constrained_layout=True)
    table = limit.table
    marked = False
    for k, row in limit.limits.iterrows():
        part = table[table["road_class"] == row["road_class"]]
        color = f"C{k}"
        kmh = part["speed"] * 3.6
        ap.semilogy(kmh, part["absorbed_power"], "o-", ms=3, color=color, label=f"class {row['road_class']}")
        ar.plot(kmh, part["seat_weighted_rms"], "o-", ms=3, color=color, label=f"class {row['road_class']}")
        if np.isfinite(row["limit_speed"]):
            ap.plot([row["limit_speed"] * 3.6], [limit.limit_w], "v", color=color, ms=8)
        bad = part[~part["valid"].astype(bool) & np.isfinite(part["absorbed_power"])]
        if len(bad):
            ap.plot(bad["speed"] * 3.6, bad["absorbed_power"], "x", color="0.4", ms=7,
                    label=None if marked else "outside the model's validity")
            marked = True
        failed = part[~np.isfinite(part["absorbed_power"])]
        if len(failed):
            ap.annotate(f"class {row['road_class']}: runs from {failed['speed'].min() * 3.6:.3g} km/h failed",
                        xy=(0.02, 0.97 - 0.05 * k), xycoords="axes fraction", fontsize=8, color=color, va="top")
    ap.axhline(limit.limit_w, color="k", ls="--", lw=1, label=f"{limit.limit_w:g} W limit")
    ap.set_ylabel("absorbed power at the driver's seat [W]")
    ar.set_ylabel("W_k weighted r.m.s. at the seat [m/s^2]")
    for ax in (ap, ar):
        ax.set_xlabel("speed [km/h]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8, loc="upper left")  # both rise with speed
    ap.set_title(f"Absorbed power against speed ({limit.vehicle.name}, {limit.vehicle.suspension})")
    ar.set_title("Weighted r.m.s. against speed")
    return fig


__all__ = ["LIMIT_W", "fig1_curves", "plot_fig1", "plot_histograms", "plot_ride_limit", "plot_seat", "plot_unit_loops"]
