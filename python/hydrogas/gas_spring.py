"""The gas spring alone, with heat transfer (docs/physics.md section 7; Pourmovahed and
Otis 1990): its force against travel and its dynamic stiffness and loss angle
against frequency, between the isothermal and the adiabatic spring.

The charge is driven through the rod's displacement with the oil taken as
incompressible (gas volume ``V_o + A_r s``); its temperature is a state, and
heat flows to the wall (at the charge temperature) through ``time_constant``.
The gas is ideal with heat capacity ratio ``gamma``, or (``gamma=None``)
real-gas nitrogen by its reference equation of state.
"""

from __future__ import annotations

import math

import numpy as np

from . import _core
from .metrics import cycle_metrics
from .parameters import Unit
from .quantities import to_si


def gas_loop(unit: Unit, frequency, amplitude, time_constant, *, gamma: float | None = 1.4, temperature="293.15 K",
             cycles: int = 6, points_per_cycle: int = 400) -> dict:
    """The gas alone under ``s = amplitude sin(2 pi frequency t)``: arrays of time,
    displacement, force (``-P A_r``), pressure, temperature (last cycle included)."""
    f = to_si(frequency, "Hz", "frequency")
    a = to_si(amplitude, "m", "amplitude")
    tau = math.inf if time_constant in (None, math.inf) else to_si(time_constant, "s", "time_constant")
    temp = to_si(temperature, "K", "temperature")
    ratio = None if gamma is None else float(gamma)
    return _core.gas_loop(unit["gas.pressure"], unit["gas.volume"], unit["piston.rod_area"], ratio, tau, temp,
                          f, a, int(cycles), int(points_per_cycle))


def limits(unit: Unit, gamma: float | None = 1.4, temperature="293.15 K") -> tuple[float, float]:
    """Isothermal and adiabatic mid-stroke rates of the gas spring (N/m): for the
    ideal gas ``P A_r^2 / V`` and ``gamma`` times it; for real nitrogen the
    gas alone with instant and with no heat exchange."""
    if gamma is not None:
        k = unit["gas.pressure"] * unit["piston.rod_area"] ** 2 / unit["gas.volume"]
        return k, gamma * k
    rates = [response(unit, [1.0], tau, gamma=None, temperature=temperature)["storage_stiffness"][0] for tau in ("1 us", math.inf)]
    return rates[0], rates[1]


def response(unit: Unit, frequencies, time_constant, *, amplitude="1 mm", gamma: float | None = 1.4, temperature="293.15 K"):
    """Dynamic stiffness of the gas alone at each frequency: a DataFrame of
    frequency, storage and loss stiffness, their modulus, the loss angle and the
    energy dissipated per cycle (the first harmonic of the last of six cycles)."""
    import pandas as pd

    rows = []
    for f in frequencies:
        loop = gas_loop(unit, f, amplitude, time_constant, gamma=gamma, temperature=temperature)
        n = 401
        t, s, force = (loop[k][-n:] for k in ("time", "displacement", "force"))
        a = float(np.max(np.abs(s)))
        m = cycle_metrics(t, s, np.gradient(s, t), force, np.zeros_like(force), float(f), a)
        rows.append({"frequency": float(f), "storage_stiffness": m["storage_stiffness"],
                     "loss_stiffness": m["loss_stiffness"], "dynamic_stiffness": m["dynamic_stiffness"],
                     "loss_angle": m["loss_angle"], "energy_per_cycle": m["energy_per_cycle"]})
    return pd.DataFrame(rows)


def plot_gas_spring(unit: Unit, time_constant, amplitude, table, *, gamma: float = 1.4, temperature="293.15 K"):
    """Two figures: force against travel (isothermal, adiabatic and the thermal model at a
    slow and a fast frequency), and dynamic stiffness and loss angle against frequency."""
    from .plotting import _pyplot

    plt = _pyplot()
    a = to_si(amplitude, "m", "amplitude")
    fig1, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    for tau, style, label in (("1 us", "k--", "isothermal"), (math.inf, "k:", "adiabatic" + ("" if gamma is None else f" (gamma {gamma:g})"))):
        edge = gas_loop(unit, 1.0, a, tau, gamma=gamma, temperature=temperature, cycles=1)
        ax.plot(-edge["displacement"] * 1e3, -edge["force"] / 1e3, style, lw=1.1, label=label)
    for f in (0.01, 10.0):
        loop = gas_loop(unit, f, a, time_constant, gamma=gamma, temperature=temperature)
        n = 401
        ax.plot(-loop["displacement"][-n:] * 1e3, -loop["force"][-n:] / 1e3, lw=1.4, label=f"thermal model, {f:g} Hz")
    ax.set_xlabel("travel [mm] (compression +)")
    ax.set_ylabel("gas force on the rod [kN]")
    gas = "real-gas nitrogen" if gamma is None else "ideal gas"
    ax.set_title(f"The gas spring ({gas}), thermal time constant {to_si(time_constant, 's', 'time_constant'):g} s")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig2, (ak, al) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    iso, adi = limits(unit, gamma, temperature)
    ak.semilogx(table["frequency"], table["storage_stiffness"] / 1e3, "o-", ms=3, label="storage K'")
    ak.semilogx(table["frequency"], table["dynamic_stiffness"] / 1e3, "-", lw=1, label="|K*|")
    ak.axhline(iso / 1e3, color="k", ls="--", lw=0.8, label="isothermal")
    ak.axhline(adi / 1e3, color="k", ls=":", lw=0.8, label="adiabatic")
    ak.set_ylabel("stiffness [kN/m]")
    ak.legend(fontsize=8)
    al.semilogx(table["frequency"], table["loss_angle"], "o-", ms=3)
    al.set_ylabel("loss angle [deg]")
    for axis in (ak, al):
        axis.set_xlabel("frequency [Hz]")
        axis.grid(alpha=0.3, which="both")
    ak.set_title("Dynamic stiffness of the gas alone")
    al.set_title("Loss angle of the gas alone")
    return fig1, fig2
