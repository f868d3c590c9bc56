"""Independent SciPy implementation of the quarter vehicle on the paper unit.

A second implementation for the tests and the alternative a Python user would
write for the benchmark (benchmarks/vehicle.py): SciPy's solve_ivp (LSODA,
Radau or BDF with the analytic Jacobian) on the 8 states
y = [z_b, v_b, z_w, v_w, P1, P2, X, V] of docs/vehicle.md's quarter vehicle with
direct mounting (the unit's Z = w, wheel travel, bump positive) and the paper
unit of docs/physics.md section 3 (eqs. 1-6, its force without the piston's
inertia, the piston's mass riding with the wheel). Does not import hydrogas
for its physics; the road comes in as samples (distance, elevation) on an
equal grid, interpolated by SciPy's natural cubic spline.

The hull share is set so that the unit carries it at mid-stroke (its static
state is docs/physics.md's initial state), the tyre deflected by the weight it carries.
"""
import math
import time as _time

import numpy as np
from scipy.integrate import BDF, LSODA, Radau, solve_ivp
from scipy.interpolate import CubicSpline

from .scipy_model import BMR, R_REG

METHODS = {c.__name__: c for c in (Radau, BDF, LSODA)}


def quarter_vehicle(params=BMR, wheel_mass=120.0, tyre_stiffness=1.2e6, tyre_damping=800.0,
                    stop_travel=0.15, stop_stiffness=5e6, stop_damping=2e6):
    """The vehicle's constants; the hull mass carried at mid-stroke."""
    p = {k: float(v) for k, v in params.items()}
    g = p["gravity"]
    p0 = p["gas.pressure"] + p["floating_piston.mass"] * g / p["floating_piston.area"]
    hull = p0 * p["piston.rod_area"] / g
    unsprung = wheel_mass + p["piston.mass"]
    return {"params": p, "hull_mass": hull, "wheel_mass": wheel_mass, "unsprung_mass": unsprung,
            "tyre_stiffness": tyre_stiffness, "tyre_damping": tyre_damping,
            "tyre_deflection": (hull + unsprung) * g / tyre_stiffness, "static_pressure": p0,
            "stop_travel": stop_travel, "stop_stiffness": stop_stiffness, "stop_damping": stop_damping}


def make_system(veh, distance, elevation, speed):
    """(rhs, jac, y0, outputs) of the quarter vehicle over the road (distance, elevation) at speed."""
    p = veh["params"]
    Ap, Ar, Af = p["piston.area"], p["piston.rod_area"], p["floating_piston.area"]
    A1, A2 = Ap - Ar, Ap
    beta, g = p["oil.bulk_modulus"], p["gravity"]
    mf, ff, Cv = p["floating_piston.mass"], p["floating_piston.friction"], p["piston.friction"]
    Po, Vo, kap = p["gas.pressure"], p["gas.volume"], p["gas.polytropic_index"]
    V1, V2 = p["chambers.rebound_volume"], p["chambers.compression_volume"]
    k = p["orifice.count"] * p["orifice.discharge_coefficient"] * p["orifice.area"] * math.sqrt(2.0 / p["oil.density"])
    r2 = R_REG * R_REG
    M, mu = veh["hull_mass"], veh["unsprung_mass"]
    kt, ct, d0 = veh["tyre_stiffness"], veh["tyre_damping"], veh["tyre_deflection"]
    ts, ks, cs = veh["stop_travel"], veh["stop_stiffness"], veh["stop_damping"]
    v = float(speed)
    # The road's spline as plain Python lists of piece coefficients (a spline object per call costs 20 us).
    spline = CubicSpline(distance, elevation, bc_type="natural")
    c = [list(row) for row in spline.c.T]  # piece i: h = c0 u^3 + c1 u^2 + c2 u + c3, u = d - x_i
    x0, dx, last = float(distance[0]), float(distance[1] - distance[0]), len(distance) - 2
    sqrt = math.sqrt

    def road(d):
        """(h, dh/dd, d2h/dd2) at distance d; level before the road starts."""
        if d <= x0:
            return 0.0, 0.0, 0.0
        i = min(int((d - x0) / dx), last)
        a, b, cc, e = c[i]
        u = d - (x0 + i * dx)
        return ((a * u + b) * u + cc) * u + e, (3.0 * a * u + 2.0 * b) * u + cc, 6.0 * a * u + 2.0 * b

    def stop(w, wd):
        """Push of the stops (N, pushing wheel and hull apart) and its partials in w, wd."""
        if w > ts:
            d = w - ts
            f = ks * d + cs * d * wd
            return (f, ks + cs * wd, cs * d) if f > 0.0 else (0.0, 0.0, 0.0)
        if -w > ts:
            d = -w - ts
            f = ks * d - cs * d * wd
            return (-f, ks - cs * wd, cs * d) if f > 0.0 else (0.0, 0.0, 0.0)
        return 0.0, 0.0, 0.0

    def parts(t, y):
        zb, vb, zw, vw, P1, P2, X, V = y
        Z, Zd = zw - zb, vw - vb  # the unit's travel is the wheel's (direct mounting, mid-stroke at static)
        h, slope, _ = road(v * t)
        raw = kt * (h - zw + d0) + ct * (v * slope - vw)
        Ft = raw if raw > 0.0 else 0.0
        dp = P2 - P1
        Q = k * dp / sqrt(sqrt(dp * dp + r2))
        PN = Po * (Vo / (Vo - Af * X)) ** kap
        Fs, _, _ = stop(Z, Zd)
        Fw = P2 * A2 - P1 * A1 + Cv * Zd + Fs
        return Z, Zd, Ft, Q, PN, Fw, raw

    def rhs(t, y):
        y = y.tolist()
        zb, vb, zw, vw, P1, P2, X, V = y
        Z, Zd, Ft, Q, PN, Fw, _ = parts(t, y)
        return [vb, (Fw - M * g) / M, vw, (Ft - Fw - mu * g) / mu,
                beta * (Q - A1 * Zd) / (V1 + A1 * Z),
                beta * (A2 * Zd - Q - Af * V) / (V2 - A2 * Z + Af * X),
                V, ((P2 - PN) * Af - mf * g - ff * V) / mf]

    def jac(t, y):
        y = y.tolist()
        zb, vb, zw, vw, P1, P2, X, V = y
        Z, Zd, Ft, Q, PN, Fw, raw = parts(t, y)
        dp = P2 - P1
        s2 = dp * dp + r2
        dQ = k * (0.5 * dp * dp + r2) / (s2 * sqrt(sqrt(s2)))
        D1, D2 = V1 + A1 * Z, V2 - A2 * Z + Af * X
        f1, f2 = beta * (Q - A1 * Zd) / D1, beta * (A2 * Zd - Q - Af * V) / D2
        _, sz, szd = stop(Z, Zd)
        # d/d(Z, Zd) of the unit's rates and of F_w; Z = zw - zb, Zd = vw - vb.
        df1 = (-f1 * A1 / D1, -beta * A1 / D1)
        df2 = (f2 * A2 / D2, beta * A2 / D2)
        dFw = (sz, Cv + szd)
        tz, tv = (-kt, -ct) if raw > 0.0 else (0.0, 0.0)
        J = np.zeros((8, 8))
        J[0, 1] = 1.0
        J[2, 3] = 1.0
        J[6, 7] = 1.0
        for row, (dz, dzd), scale in ((1, dFw, 1.0 / M), (3, dFw, -1.0 / mu), (4, df1, 1.0), (5, df2, 1.0)):
            J[row, 2] += dz * scale
            J[row, 0] -= dz * scale
            J[row, 3] += dzd * scale
            J[row, 1] -= dzd * scale
        J[3, 2] += tz / mu
        J[3, 3] += tv / mu
        for row, scale in ((1, 1.0 / M), (3, -1.0 / mu)):
            J[row, 4] = -A1 * scale
            J[row, 5] = A2 * scale
        c1, c2 = beta * dQ / D1, beta * dQ / D2
        J[4, 4], J[4, 5] = -c1, c1
        J[5, 4], J[5, 5], J[5, 6], J[5, 7] = c2, -c2, -f2 * Af / D2, -beta * Af / D2
        dPN = kap * PN * Af / (Vo - Af * X)
        J[7, 5], J[7, 6], J[7, 7] = Af / mf, -Af * dPN / mf, -ff / mf
        return J

    def outputs(t, y):
        """Hull acceleration, wheel travel, unit force (tension positive), tyre force at each sample."""
        acc, travel, force, tyre = [], [], [], []
        for tk, yk in zip(t, y.T):
            yk = yk.tolist()
            Z, Zd, Ft, Q, PN, Fw, _ = parts(tk, yk)
            acc.append((Fw - M * g) / M)
            travel.append(Z)
            force.append(-(yk[5] * A2 - yk[4] * A1 + Cv * Zd))
            tyre.append(Ft)
        return {"hull_heave_acc": np.array(acc), "wheel_travel": np.array(travel),
                "unit_force": np.array(force), "tyre_force": np.array(tyre)}

    P0 = veh["static_pressure"]
    return rhs, jac, [0.0, 0.0, 0.0, 0.0, P0, P0, 0.0, 0.0], outputs


def ride(veh, distance, elevation, speed, times, rtol=1e-6, method="LSODA", shortest=1.0 / 2.83):
    """The quarter vehicle from static equilibrium, sampled at times; outputs, steps, seconds
    (solve_ivp's) and output_seconds (forming the output series from its solution).

    Steps are held to an eighth of the time a wheel takes over the road's
    shortest wavelength `shortest` (m), as the core holds its own.
    """
    rhs, jac, y0, outputs = make_system(veh, distance, elevation, speed)
    p = veh["params"]
    Po = p["gas.pressure"]
    xs = p["piston.rod_area"] / p["floating_piston.area"] * 1e-3
    atol = rtol * np.array([1.0, 1.0, 1.0, 1.0, Po, Po, xs, xs * 3000.0])
    t0 = _time.process_time()
    sol = solve_ivp(rhs, (0.0, float(times[-1])), y0, method=METHODS[method], t_eval=times, rtol=rtol, atol=atol,
                    jac=jac, max_step=shortest / (8.0 * speed))
    seconds = _time.process_time() - t0
    if not sol.success:
        raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
    t1 = _time.process_time()
    out = outputs(sol.t, sol.y)
    # The series themselves are part of the job (the core forms them as it samples): timed apart.
    output_seconds = _time.process_time() - t1
    out.update({"time": sol.t, "nfev": sol.nfev, "njev": sol.njev, "seconds": seconds, "output_seconds": output_seconds})
    return out
