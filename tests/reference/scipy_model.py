"""Independent NumPy/SciPy implementation of the hydro-gas "paper" model.

Reference for the Rust core (second implementation in the test suite) and the
"alternative a user would pick" in benchmarks (SciPy solve_ivp: Radau/BDF with an
analytic Jacobian, or LSODA).  Follows docs/physics.md sections 2-4; equation
numbers (1)-(6) below are the paper's, as quoted there.  Does not import hydrogas.

State y = [P1, P2, X, V], V = dX/dt.  Imposed motion s(t) = A sin(w t), Z = -s.
"""
import math
import time as _time

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, Radau, solve_ivp

METHODS = {c.__name__: c for c in (Radau, BDF, LSODA, RK45, RK23, DOP853)}

# docs/physics.md section 4, SI units.
BMR = {
    "orifice.area": 2.37583e-5, "orifice.count": 1, "orifice.discharge_coefficient": 0.65,
    "oil.density": 870.0, "oil.bulk_modulus": 1.3e9,
    "piston.area": 0.007697, "piston.rod_area": 0.005026, "piston.mass": 2.248,
    "piston.friction": 0.25,
    "floating_piston.area": 0.003216, "floating_piston.mass": 1.316,
    "floating_piston.friction": 0.3,
    "gas.pressure": 10e6, "gas.volume": 0.001351, "gas.polytropic_index": 1.35,
    "chambers.rebound_volume": 0.000520, "chambers.compression_volume": 0.001039,
    "gravity": 9.81,
}

R_REG = 1.0  # Pa: the sign-sqrt of eq. (1) is regularised within ~R_REG of dp = 0


def make_system(params, frequency, amplitude):
    """Return (rhs, jac, y0, aux) for the paper model under s = A sin(2 pi f t).

    rhs works on plain Python floats (with 4 states, per-call array work would
    dominate) and returns a list; jac returns a 4x4 array.  aux(t, y) gives
    (force, Q, P_N), vectorised, for reporting.
    """
    p = {k: float(v) for k, v in params.items()}
    Ap, Ar, Af = p["piston.area"], p["piston.rod_area"], p["floating_piston.area"]
    A1, A2 = Ap - Ar, Ap                                   # section 1
    beta, g = p["oil.bulk_modulus"], p["gravity"]
    mf, ff = p["floating_piston.mass"], p["floating_piston.friction"]
    mp, Cv = p["piston.mass"], p["piston.friction"]
    Po, Vo, kap = p["gas.pressure"], p["gas.volume"], p["gas.polytropic_index"]
    V1, V2 = p["chambers.rebound_volume"], p["chambers.compression_volume"]
    k = (p["orifice.count"] * p["orifice.discharge_coefficient"] * p["orifice.area"]
         * math.sqrt(2.0 / p["oil.density"]))
    r2 = R_REG * R_REG
    A, w = float(amplitude), 2.0 * math.pi * float(frequency)
    sin, cos, sqrt = math.sin, math.cos, math.sqrt

    def rhs(t, y):
        P1, P2, X, V = y.tolist()
        st = sin(w * t)
        Z, Zd = -A * st, -A * w * cos(w * t)
        dp = P2 - P1
        Q = k * dp / sqrt(sqrt(dp * dp + r2))                       # eq. (1), regularised
        PN = Po * (Vo / (Vo - Af * X)) ** kap                       # eqs. (5), (6)
        return [beta * (Q - A1 * Zd) / (V1 + A1 * Z),               # eq. (2)
                beta * (A2 * Zd - Q - Af * V) / (V2 - A2 * Z + Af * X),  # eq. (3)
                V,
                ((P2 - PN) * Af - mf * g - ff * V) / mf]            # eq. (4)

    def jac(t, y):
        P1, P2, X, V = y.tolist()
        Z, Zd = -A * sin(w * t), -A * w * cos(w * t)
        dp = P2 - P1
        s2 = dp * dp + r2
        Q = k * dp / sqrt(sqrt(s2))
        dQ = k * (0.5 * dp * dp + r2) / (s2 * sqrt(sqrt(s2)))       # dQ/d(dp)
        D1, D2 = V1 + A1 * Z, V2 - A2 * Z + Af * X
        VN = Vo - Af * X
        PN = Po * (Vo / VN) ** kap
        dPN = kap * PN * Af / VN                                    # dP_N/dX
        f2 = beta * (A2 * Zd - Q - Af * V) / D2
        c1, c2 = beta * dQ / D1, beta * dQ / D2
        return np.array([[-c1, c1, 0.0, 0.0],
                         [c2, -c2, -f2 * Af / D2, -beta * Af / D2],  # D2 depends on X
                         [0.0, 0.0, 0.0, 1.0],
                         [0.0, Af / mf, -Af * dPN / mf, -ff / mf]])

    def aux(t, y):
        """Vectorised over t (shape (N,)) and y (shape (4, N)): force, Q, P_N."""
        P1, P2, X, _ = y
        dp = P2 - P1
        Zd, Zdd = -A * w * np.cos(w * t), A * w * w * np.sin(w * t)
        Fc = P2 * A2 - P1 * A1 + Cv * Zd + mp * Zdd                 # section 3, force
        return -Fc, k * dp / (dp * dp + r2) ** 0.25, Po * (Vo / (Vo - Af * X)) ** kap

    P0 = Po + mf * g / Af                                           # initial equilibrium
    return rhs, jac, [P0, P0, 0.0, 0.0], aux


def _counting(base):
    """Subclass of an OdeSolver that counts accepted steps (solve_ivp does not)."""
    class Counted(base):
        nsteps = 0

        def _step_impl(self):
            ok, msg = super()._step_impl()
            if ok:
                Counted.nsteps += 1
            return ok, msg
    return Counted


def simulate_sine(params, frequency, amplitude, cycles=5, points_per_cycle=720,
                  rtol=1e-10, method="Radau", use_jacobian=True):
    """Integrate the paper model under s(t) = A sin(2 pi f t) from rest at mid-stroke.

    Samples at t_k = k / (f M), k = 0..N M.  Returns numpy arrays time, displacement
    (s, extension positive), velocity (ds/dt), force (tension positive), p1, p2,
    p_gas, x_float, v_float, flow, and nfev, njev, nsteps (accepted steps) and
    seconds (wall time of the solve_ivp call alone).
    """
    f, A = float(frequency), float(amplitude)
    w = 2.0 * math.pi * f
    rhs, jac, y0, aux = make_system(params, f, A)
    t_eval = np.arange(cycles * points_per_cycle + 1) / (f * points_per_cycle)
    Po = float(params["gas.pressure"])
    xs = float(params["piston.rod_area"]) / float(params["floating_piston.area"]) * max(A, 1e-3)
    atol = rtol * np.array([Po, Po, xs, xs * w])
    solver = _counting(METHODS[method] if isinstance(method, str) else method)
    kw = {"jac": jac} if use_jacobian and method in ("Radau", "BDF", "LSODA") else {}
    t0 = _time.perf_counter()
    sol = solve_ivp(rhs, (0.0, cycles / f), y0, method=solver, t_eval=t_eval,
                    rtol=rtol, atol=atol, **kw)
    seconds = _time.perf_counter() - t0
    if not sol.success:
        raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
    t, y = sol.t, sol.y
    force, flow, p_gas = aux(t, y)
    return {"time": t, "displacement": A * np.sin(w * t), "velocity": A * w * np.cos(w * t),
            "force": force, "p1": y[0], "p2": y[1], "p_gas": p_gas, "x_float": y[2],
            "v_float": y[3], "flow": flow, "nfev": sol.nfev, "njev": sol.njev,
            "nsteps": solver.nsteps, "seconds": seconds}


def static_force_incompressible(params, s):
    """Static gas-spring force (tension positive) at displacement s, incompressible oil.

    Z = -s; the floating piston moves X = (A_r/A_f) Z, so V_N = V_o - A_r Z (eq. 6),
    P_N by eq. (5), P_1 = P_2 = P_N + m_f g / A_f (eq. 4 at rest), force = -P_2 A_r.
    """
    Z = -np.asarray(s, dtype=float)
    Ar, Af = float(params["piston.rod_area"]), float(params["floating_piston.area"])
    Po, Vo = float(params["gas.pressure"]), float(params["gas.volume"])
    PN = Po * (Vo / (Vo - Ar * Z)) ** float(params["gas.polytropic_index"])
    return -(PN + float(params["floating_piston.mass"]) * float(params["gravity"]) / Af) * Ar


def simulate_motion(params, position, velocity, acceleration, t_eval, rtol=1e-9, method="Radau"):
    """Integrate the paper model under an arbitrary imposed motion s(t) (extension
    positive) given by three scalar callables: s, ds/dt and d2s/dt2.  Starts from
    rest at mid-stroke, so the motion must start there at rest (s(0) = 0, ds/dt(0) = 0).

    The same equations as `make_system` (sections 3-4 of docs/physics.md); returns
    time, displacement, velocity and force (tension positive) at ``t_eval``.
    """
    p = {k: float(v) for k, v in params.items()}
    Ap, Ar, Af = p["piston.area"], p["piston.rod_area"], p["floating_piston.area"]
    A1, A2 = Ap - Ar, Ap
    beta, g = p["oil.bulk_modulus"], p["gravity"]
    mf, ff = p["floating_piston.mass"], p["floating_piston.friction"]
    mp, Cv = p["piston.mass"], p["piston.friction"]
    Po, Vo, kap = p["gas.pressure"], p["gas.volume"], p["gas.polytropic_index"]
    V1, V2 = p["chambers.rebound_volume"], p["chambers.compression_volume"]
    k = (p["orifice.count"] * p["orifice.discharge_coefficient"] * p["orifice.area"]
         * math.sqrt(2.0 / p["oil.density"]))
    r2 = R_REG * R_REG
    sqrt = math.sqrt

    def rhs(t, y):
        P1, P2, X, V = y.tolist()
        Z, Zd = -float(position(t)), -float(velocity(t))
        dp = P2 - P1
        Q = k * dp / sqrt(sqrt(dp * dp + r2))
        PN = Po * (Vo / (Vo - Af * X)) ** kap
        return [beta * (Q - A1 * Zd) / (V1 + A1 * Z),
                beta * (A2 * Zd - Q - Af * V) / (V2 - A2 * Z + Af * X),
                V,
                ((P2 - PN) * Af - mf * g - ff * V) / mf]

    def jac(t, y):
        P1, P2, X, V = y.tolist()
        Z, Zd = -float(position(t)), -float(velocity(t))
        dp = P2 - P1
        s2 = dp * dp + r2
        Q = k * dp / sqrt(sqrt(s2))
        dQ = k * (0.5 * dp * dp + r2) / (s2 * sqrt(sqrt(s2)))
        D1, D2 = V1 + A1 * Z, V2 - A2 * Z + Af * X
        VN = Vo - Af * X
        PN = Po * (Vo / VN) ** kap
        dPN = kap * PN * Af / VN
        f2 = beta * (A2 * Zd - Q - Af * V) / D2
        c1, c2 = beta * dQ / D1, beta * dQ / D2
        return np.array([[-c1, c1, 0.0, 0.0],
                         [c2, -c2, -f2 * Af / D2, -beta * Af / D2],
                         [0.0, 0.0, 0.0, 1.0],
                         [0.0, Af / mf, -Af * dPN / mf, -ff / mf]])

    t_eval = np.asarray(t_eval, dtype=float)
    P0 = Po + mf * g / Af
    xs = Ar / Af * 0.01
    atol = rtol * np.array([Po, Po, xs, xs * 10.0])
    sol = solve_ivp(rhs, (0.0, float(t_eval[-1])), [P0, P0, 0.0, 0.0], method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol, jac=jac)
    if not sol.success:
        raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
    t, (P1, P2, _, _) = sol.t, sol.y
    s = np.array([position(x) for x in t])
    v = np.array([velocity(x) for x in t])
    a = np.array([acceleration(x) for x in t])
    force = -(P2 * A2 - P1 * A1 - Cv * v - mp * a)
    return {"time": t, "displacement": s, "velocity": v, "force": force}
