#!/usr/bin/python3
"""A prototype, for docs/benchmarks.md ("Stiffness, measured"): Cox and Matthews' ETDRK4 on the
paper's closed loop (closed_loop.py), with the momentum damping -K_p M^-1 p as the exactly
integrated linear part (phi-functions from its eigendecomposition) and step doubling for the
error (the same RMS norm and tolerances as dptune's Dormand-Prince, local extrapolation), and
Lawson's integrating-factor form of Dormand-Prince 5(4) with the same linear part (its own
embedded error, FSAL). It answers one question: once the stability cap is gone, how long may the
steps be? Not a solver for use.

    /usr/bin/python3 bench/peers/etd_prototype.py
"""
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from closed_loop import KP, MI, rhs  # noqa: E402

A = -np.diag(KP) @ MI  # dp/dt's constant linear part
LAM, VEC = np.linalg.eig(A)
LAM, VEC = LAM.real, VEC.real  # -K_p M^-1 is similar to a symmetric matrix: real eigenvalues
VEC_INV = np.linalg.inv(VEC)
_PHI_CACHE = {}


def phis(h):
    """exp(hA), phi1(hA), phi2(hA), phi3(hA) (the eigenvalues are far from 0: no series needed)."""
    if h not in _PHI_CACHE:
        z = h * LAM
        e = np.exp(z)
        diag = [e, np.expm1(z) / z, (e - 1 - z) / z**2, (e - 1 - z - z**2 / 2) / z**3]
        _PHI_CACHE[h] = [VEC @ np.diag(d) @ VEC_INV for d in diag]
    return _PHI_CACHE[h]


def apply(block, scalar, v):
    """block on the momenta (states 3..5), scalar times the identity on the other states."""
    out = scalar * v
    out[3:6] = block @ v[3:6]
    return out


class Episode:
    def __init__(self, kq):
        self.kq = kq
        self.rhs_evaluations = 0

    def nonlinear(self, t, x):
        self.rhs_evaluations += 1
        f = rhs(t, x, self.kq)
        f[3:6] -= A @ x[3:6]
        return f

    def step(self, t, x, h, n_x):
        """One ETDRK4 step from x (n_x = its nonlinear part, shared with the caller)."""
        e, p1, p2, p3 = phis(h)
        e2, q1, _, _ = phis(h / 2)
        a = apply(e2, 1, x) + (h / 2) * apply(q1, 1, n_x)
        n_a = self.nonlinear(t + h / 2, a)
        b = apply(e2, 1, x) + (h / 2) * apply(q1, 1, n_a)
        n_b = self.nonlinear(t + h / 2, b)
        c = apply(e2, 1, a) + (h / 2) * apply(q1, 1, 2 * n_b - n_x)
        n_c = self.nonlinear(t + h, c)
        # Off the momenta the phi-functions are 1, 1/2, 1/6: the weights become RK4's.
        return apply(e, 1, x) + h * (apply(p1 - 3 * p2 + 4 * p3, 1 / 6, n_x) +
                                     apply(2 * (p2 - 2 * p3), 1 / 3, n_a + n_b) +
                                     apply(4 * p3 - p2, 1 / 6, n_c))

    def run(self, rtol, atol, t_final=1500.0):
        x = np.zeros(13)
        x[0:3] = [-10, -10, 4]
        t, h, accepted, rejected = 0.0, 0.01, 0, 0
        n_x = self.nonlinear(t, x)
        while t < t_final:
            h = min(h, t_final - t)
            full = self.step(t, x, h, n_x)
            half = self.step(t, x, h / 2, n_x)
            two = self.step(t + h / 2, half, h / 2, self.nonlinear(t + h / 2, half))
            scale = atol + rtol * np.maximum(abs(x), abs(two))
            err = np.sqrt(np.mean(((two - full) / 15 / scale) ** 2))
            if err <= 1:
                t += h
                x = two + (two - full) / 15
                n_x = self.nonlinear(t, x)
                accepted += 1
            else:
                rejected += 1
            h *= min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** (-1 / 5)))
        return x[9], accepted, rejected


# Dormand-Prince 5(4): nodes, stages, the 5th-order weights and the embedded 4th-order ones.
DP_C = [0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1]
DP_A = [[], [1 / 5], [3 / 40, 9 / 40], [44 / 45, -56 / 15, 32 / 9],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
        [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]]
DP_BH = [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]


def exp_a(s):
    """exp(s A) on the momenta."""
    return VEC @ np.diag(np.exp(s * LAM)) @ VEC_INV


def lawson_dp5(kq, rtol, atol, t_final=1500.0):
    """Dormand-Prince on v = exp(-tA) x, step by step: stage i is exp(c_i h A) x plus the
    stages' nonlinear parts carried by exp((c_i - c_j) h A)."""
    episode = Episode(kq)
    x = np.zeros(13)
    x[0:3] = [-10, -10, 4]
    t, h, accepted = 0.0, 0.01, 0
    n_x = episode.nonlinear(t, x)
    while t < t_final:
        h = min(h, t_final - t)
        stages, n = [x], [n_x]
        for i in range(1, 7):
            xi = apply(exp_a(DP_C[i] * h), 1, x)
            for j, a in enumerate(DP_A[i]):
                if a != 0:
                    xi = xi + h * a * apply(exp_a((DP_C[i] - DP_C[j]) * h), 1, n[j])
            stages.append(xi)
            n.append(episode.nonlinear(t + DP_C[i] * h, xi))
        x_new = stages[6]  # FSAL: the last stage is the 5th-order solution
        x_hat = apply(exp_a(h), 1, x) + h * sum(
            DP_BH[j] * apply(exp_a((1 - DP_C[j]) * h), 1, n[j]) for j in range(7))
        scale = atol + rtol * np.maximum(abs(x), abs(x_new))
        err = np.sqrt(np.mean(((x_new - x_hat) / scale) ** 2))
        if err <= 1:
            t, x, n_x = t + h, x_new, n[6]
            accepted += 1
        h *= min(10.0, max(0.2, 0.9 * max(err, 1e-10) ** (-0.2)))
    return x[9], accepted, episode.rhs_evaluations


def main():
    x0 = np.zeros(13)
    x0[0:3] = [-10, -10, 4]
    for kq in (np.ones(3), np.array([10.0, 10.0, 0.001])):
        ref = solve_ivp(rhs, (0, 1500), x0, method="DOP853", rtol=1e-12, atol=1e-14,
                        args=(kq,)).y[9, -1]
        for rtol, atol in ((1e-6, 1e-9), (1e-7, 1e-10)):
            episode = Episode(kq)
            ise, accepted, rejected = episode.run(rtol, atol)
            print(f"K_q = {kq}, ETDRK4, rtol {rtol:g} atol {atol:g}: {accepted} steps "
                  f"({rejected} rejected), {episode.rhs_evaluations} right-hand sides, ISE "
                  f"relative error {abs(ise - ref) / ref:.1e}")
        ise, accepted, evaluations = lawson_dp5(kq, 1e-6, 1e-9)
        print(f"K_q = {kq}, Lawson DP5, rtol 1e-06 atol 1e-09: {accepted} steps, {evaluations} "
              f"right-hand sides, ISE relative error {abs(ise - ref) / ref:.1e}")


if __name__ == "__main__":
    main()
