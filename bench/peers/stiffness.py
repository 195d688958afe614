#!/usr/bin/python3
"""Why the paper's calm episode takes ~1000 steps, and what a stiff-aware method would save
(docs/benchmarks.md, "Where a calm episode's time goes"). On the closed loop of closed_loop.py
(the same 13 states as dptune's episode) at three gain sets:

- SciPy's RK45 (Dormand-Prince, as dptune), DOP853, Radau, BDF and LSODA at dptune's tolerances
  (rtol 1e-6, atol 1e-9): steps, right-hand sides, Jacobians, LU decompositions, and the ISE's
  relative error against DOP853 at rtol 1e-12 / atol 1e-14;
- how many of RK45's steps are at the stability cap (>= 1.3 s);
- the eigenvalues of the Jacobian of the first 9 states (finite differences) along the
  reference trajectory, whole and without the momentum damping -K_p M^-1 p (a constant linear
  term: what an exponential or IMEX method would take exactly).

    /usr/bin/python3 bench/peers/stiffness.py
"""
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from closed_loop import KP, MI, rhs  # noqa: E402

GAIN_SETS = [np.ones(3), np.array([10.0, 10.0, 10.0]), np.array([10.0, 10.0, 0.001])]
METHODS = ["RK45", "DOP853", "Radau", "BDF", "LSODA"]


def jacobian(t, x, kq):
    """d(rhs)/dx over the 9 plant and controller states, forward differences."""
    f0 = rhs(t, x, kq)[:9]
    j = np.zeros((9, 9))
    for i in range(9):
        h = 1e-7 * max(1.0, abs(x[i]))
        xp = x.copy()
        xp[i] += h
        j[:, i] = (rhs(t, xp, kq)[:9] - f0) / h
    return j


def main():
    x0 = np.zeros(13)
    x0[0:3] = [-10, -10, 4]
    damping = -np.diag(KP) @ MI  # dp/dt's constant linear part
    print("eigenvalues of -K_p M^-1:", np.round(np.linalg.eigvals(damping), 3))
    for kq in GAIN_SETS:
        ref = solve_ivp(rhs, (0, 1500), x0, method="DOP853", rtol=1e-12, atol=1e-14, args=(kq,))
        ise_ref = ref.y[9, -1]
        print(f"K_q = {kq}: reference ISE {ise_ref:.12f}")
        for m in METHODS:
            s = solve_ivp(rhs, (0, 1500), x0, method=m, rtol=1e-6, atol=1e-9, args=(kq,))
            err = abs(s.y[9, -1] - ise_ref) / ise_ref
            print(f"  {m:6s} steps {len(s.t) - 1:5d}  rhs {s.nfev:6d}  jacobians {s.njev:3d}  "
                  f"LU {s.nlu:4d}  ISE relative error {err:.1e}")
        rk45 = solve_ivp(rhs, (0, 1500), x0, method="RK45", rtol=1e-6, atol=1e-9, args=(kq,))
        h = np.diff(rk45.t)
        capped = h >= 1.3
        print(f"  RK45 steps of at least 1.3 s: {capped.sum()} of {len(h)}, spanning "
              f"{h[capped].sum():.0f} s; the first such step at t = {rk45.t[np.argmax(capped)]:.1f} s")
        for t in (0.0, 100.0, 750.0, 1500.0):
            k = min(int(np.searchsorted(ref.t, t)), len(ref.t) - 1)
            j = jacobian(ref.t[k], ref.y[:, k], kq)
            rest = j.copy()
            rest[3:6, 3:6] -= damping
            print(f"  t = {ref.t[k]:6.1f}: max |eigenvalue| {abs(np.linalg.eigvals(j)).max():.3f}, "
                  f"without the damping term {abs(np.linalg.eigvals(rest)).max():.3f}")


if __name__ == "__main__":
    main()
