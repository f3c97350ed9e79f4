#!/usr/bin/python3
"""The peer baseline for `fjr optimize scenarios/paper_r10.yaml`: what a SciPy user would write.

The paper's R = 10 case in one Python process: eq. (1) with the backstepping law (7) inside the
right-hand side, J = int_0^T e^T Q e + R (u - u_ss)^2 dt as a fifth state, integrated by
scipy.integrate.solve_ivp (LSODA, rtol 1e-10, atol 1e-12); the gains by scipy.optimize.minimize
(BFGS) with central finite differences in scaled gains z_i = l_i / max(|l_i(0)|, 1) (step 1e-6,
as fjr), restarted from its best point while a restart gains anything (as fjr). Candidates that
fail the Hurwitz test of eq. (8) get a large finite J.

    bench/scipy_baseline.py [--max-restarts N] [--json]

Prints the wall time, the J evaluations and the best J; --json prints one JSON line instead.
Needs python3-scipy (Debian).
"""
import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize

k, Mgl, Jm, I = 31.0, 0.8, 0.004, 0.031
NU1, NU2, NU3, NU4, NU5 = -k / I, Mgl / I, k / I, k / Jm, 1.0 / Jm
Q = (1.0, 0.01, 0.01, 0.01)
R = 10.0
T = 7.0
START = (3.28, -703.66, 1416.4, 25.2)
SCALE = tuple(max(abs(v), 1.0) for v in START)


def xd(t):
    """x_d = 1 + sin(2t + pi/2) cos(3t) = 1 + (cos t + cos 5t) / 2 and its derivatives 0..5."""
    d = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for w in (1.0, 5.0):
        for n in range(6):
            d[n] += 0.5 * w ** n * math.sin(w * t + math.pi / 2 + n * math.pi / 2)
    return d


def law(l, x, d):
    """Eq. (7) by the recursion of Sec. 3.1 (derivatives along eq. (1)); returns u and e."""
    x1, x2, x3, x4 = x
    s1, c1 = math.sin(x1), math.cos(x1)
    f1 = NU1 * x1 + NU2 * s1
    df1 = (NU1 + NU2 * c1) * x2
    x2dot = f1 + NU3 * x3
    x2ddot = df1 + NU3 * x4
    ddf1 = (NU1 + NU2 * c1) * x2dot - NU2 * s1 * x2 * x2
    e1, de1, dde1, ddde1 = x1 - d[0], x2 - d[1], x2dot - d[2], x2ddot - d[3]
    phi1 = d[1] - l[0] * e1
    dphi1, ddphi1, dddphi1 = d[2] - l[0] * de1, d[3] - l[0] * dde1, d[4] - l[0] * ddde1
    e2, de2, dde2 = x2 - phi1, x2dot - dphi1, x2ddot - ddphi1
    phi2 = (-f1 + dphi1 - e1 - l[1] * e2) / NU3
    dphi2 = (-df1 + ddphi1 - de1 - l[1] * de2) / NU3
    ddphi2 = (-ddf1 + dddphi1 - dde1 - l[1] * dde2) / NU3
    e3, de3 = x3 - phi2, x4 - dphi2
    phi3 = dphi2 - NU3 * e2 - l[2] * e3
    dphi3 = ddphi2 - NU3 * de2 - l[2] * de3
    e4 = x4 - phi3
    u = (-NU4 * (x1 - x3) + dphi3 - e3 - l[3] * e4) / NU5
    return u, (e1, e2, e3, e4)


def u_ss(d):
    s, c = math.sin(d[0]), math.cos(d[0])
    return (d[4] - NU1 * NU4 * d[0] - NU3 * NU4 * d[0] + NU4 * d[2] - NU1 * d[2] - NU2 * d[2] * c
            - NU2 * NU4 * s + NU2 * d[1] * d[1] * s) / (NU3 * NU5)


def hurwitz(l):
    A = np.array([[-l[0], 1, 0, 0], [-1, -l[1], NU3, 0], [0, -NU3, -l[2], 1], [0, 0, -1, -l[3]]])
    return bool(np.all(np.linalg.eigvals(A).real < 0))


EVALS = [0]


def J_of(l):
    EVALS[0] += 1

    def rhs(t, y):
        d = xd(t)
        u, e = law(l, y[:4], d)
        du = u - u_ss(d)
        return [y[1], NU1 * y[0] + NU2 * math.sin(y[0]) + NU3 * y[2], y[3],
                NU4 * (y[0] - y[2]) + NU5 * u,
                Q[0] * e[0] ** 2 + Q[1] * e[1] ** 2 + Q[2] * e[2] ** 2 + Q[3] * e[3] ** 2 + R * du * du]

    sol = solve_ivp(rhs, (0.0, T), [0.0, 0.0, 0.0, 0.0, 0.0], method="LSODA", rtol=1e-10,
                    atol=1e-12)
    return float(sol.y[4, -1]) if sol.success else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max-restarts", type=int, default=8)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    t0 = time.monotonic()
    J0 = J_of(START)
    penalty = 10 * abs(J0) + 1
    best = [J0, np.array(START)]

    def f(z):
        l = z * SCALE
        if not hurwitz(l):
            return penalty
        J = J_of(l)
        if not math.isfinite(J):
            return penalty
        if J < best[0]:
            best[0], best[1] = J, l.copy()
        return J

    def grad(z, h=1e-6):
        g = np.zeros(4)
        for i in range(4):
            zp, zm = z.copy(), z.copy()
            zp[i] += h
            zm[i] -= h
            g[i] = (f(zp) - f(zm)) / (2 * h)
        return g

    z = np.array(START) / SCALE
    restarts = 0
    for r in range(a.max_restarts + 1):
        before = best[0]
        minimize(f, z, jac=grad, method="BFGS", options={"gtol": 1e-9, "maxiter": 2000})
        z = best[1] / SCALE
        restarts = r
        if r > 0 and not best[0] < before - 1e-13 * abs(before):
            break
    wall = time.monotonic() - t0
    out = {"wall_s": wall, "J_evaluations": EVALS[0], "restarts": restarts, "best_J": best[0],
           "best_gains": [float(v) for v in best[1]]}
    if a.json:
        print(json.dumps(out))
    else:
        print(f"scipy BFGS + solve_ivp LSODA: best J {best[0]:.10f} at {out['best_gains']}, "
              f"{EVALS[0]} J evaluations, {restarts} restart(s), {wall:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
