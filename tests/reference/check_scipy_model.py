"""Hand-run self-check of tests/reference/scipy_model.py (not collected by pytest).

    /work/main/.venv/bin/python tests/reference/check_scipy_model.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_model import BMR, make_system, simulate_sine, static_force_incompressible  # noqa: E402

failures = []


def check(name, ok, detail):
    print(f"[{'ok' if ok else 'FAIL'}] {name}: {detail}")
    if not ok:
        failures.append(name)


# 1. Analytic Jacobian vs central finite differences.
rhs, jac, y0, _ = make_system(BMR, 2.0, 0.025)
states = [  # (t, y, FD steps)
    (0.03, y0, [1e-3, 1e-3, 1e-9, 1e-6]),  # dp = 0: step << r
    (0.10, [9.8e6, 1.02e7, 1.2e-3, 0.15], [10.0, 10.0, 1e-9, 1e-6]),
    (0.37, [4.0e6, 1.6e7, -2.0e-3, -0.4], [10.0, 10.0, 1e-9, 1e-6]),
    (0.21, [1.0e5, 1.0e5 + 3.0, 5e-4, 0.02], [1e-3, 1e-3, 1e-9, 1e-6]),  # dp ~ 3 r
]
worst = 0.0
for t, y, h in states:
    y = np.array(y, float)
    J = jac(t, y)
    Jfd = np.empty((4, 4))
    for j in range(4):
        yp, ym = y.copy(), y.copy()
        yp[j] += h[j]
        ym[j] -= h[j]
        Jfd[:, j] = (np.array(rhs(t, yp)) - np.array(rhs(t, ym))) / (yp[j] - ym[j])
    nz = J != 0
    assert np.all(Jfd[~nz] == 0), (J, Jfd)
    worst = max(worst, float(np.max(np.abs(Jfd[nz] - J[nz]) / np.abs(J[nz]))))
check("jacobian vs central FD", worst < 1e-5, f"max rel err {worst:.2e}")

# 2. Amplitude 0 stays in static equilibrium.
F0 = -(BMR["gas.pressure"] + BMR["floating_piston.mass"] * BMR["gravity"]
       / BMR["floating_piston.area"]) * BMR["piston.rod_area"]
r = simulate_sine(BMR, 2.0, 0.0, cycles=2)
dev = float(np.max(np.abs(r["force"] / F0 - 1)))
check("amplitude 0 force", dev < 1e-9, f"F0 = {F0:.3f} N, max rel dev {dev:.1e}")
sdev = abs(static_force_incompressible(BMR, 0.0) / F0 - 1)
rate = -np.gradient(static_force_incompressible(BMR, [-1e-6, 0, 1e-6]), 1e-6)[1]
check("static closed form at s = 0", sdev < 1e-15, f"rel dev {sdev:.1e}; rate {rate/1e3:.1f} kN/m")

# 3. 2 Hz / 25 mm, 5 cycles: last-cycle force range; Radau vs LSODA at rtol 1e-10.
M = 720
runs = {m: simulate_sine(BMR, 2.0, 0.025, method=m) for m in ("Radau", "LSODA")}
last = runs["Radau"]["force"][-(M + 1):]
lo, hi = last.min() / 1e3, last.max() / 1e3
check("2 Hz/25 mm last-cycle range", abs(lo + 57.2) < 0.1 and abs(hi + 44.4) < 0.1,
      f"{lo:.3f} .. {hi:.3f} kN (expected about -57.2 .. -44.4)")
ptp = np.ptp(runs["Radau"]["force"])
d = float(np.max(np.abs(runs["Radau"]["force"] - runs["LSODA"]["force"])) / ptp)
check("Radau vs LSODA @1e-10", d < 1e-5, f"max |dF| / ptp(F) = {d:.1e} (ptp {ptp/1e3:.3f} kN)")

# 4. Timings (seconds of the solve_ivp call alone).
print("\ncase           rtol   method      seconds   nfev   njev  nsteps  min P1 [MPa]")
for f, A in ((2.0, 0.025), (5.0, 0.050)):
    for rtol in (1e-6, 1e-10):
        for m, jc in (("Radau", True), ("LSODA", True), ("LSODA", False)):
            r = simulate_sine(BMR, f, A, rtol=rtol, method=m, use_jacobian=jc)
            label = m + ("+jac" if jc else "")
            print(f"{f:.0f} Hz/{A*1e3:.0f} mm   {rtol:.0e}  {label:10s} {r['seconds']:8.3f} "
                  f"{r['nfev']:6d} {r['njev']:6d} {r['nsteps']:7d}  {r['p1'].min()/1e6:9.2f}")

print("\nall checks passed" if not failures else f"\nFAILED: {failures}")
sys.exit(1 if failures else 0)
