#!/usr/bin/python3
"""SciPy baseline for hytrack-bench's BM_ArmTracking: the two-link arm of
examples/scenarios/arm-floor.yaml tracking its generated periodic reference with the
computed-torque PD, as a plain solve_ivp (DOP853) event loop at the same tolerances.

Same model and law as hytrack: planar_arm (l = 0.5 m, m = 1 kg, uniform links, g = 9.81,
e = 0.7), the reference's quintic flights between impacts at q* = (0.6, -1.2) every 0.5 s with
v- = (-2, 0) and v+ from Newton's law, u = M(x)(r'' - Kp e - Kd e') + h(x) with Kp = 100,
Kd = 20, the plant's impacts as terminal events on its tip height (direction -1) followed by
Newton's law, the reference's impact times as segment ends. x(0) = (0.62, -1.21), v(0) = v+.
Prints one JSON object: the best seconds per run and the plant's impact times.

Usage: /usr/bin/python3 bench/scipy_arm_baseline.py [--repeat N] [--rtol R]
"""
import argparse
import json
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

L1 = L2 = 0.5
M1 = M2 = 1.0
LC1, LC2 = L1 / 2, L2 / 2
I1, I2 = M1 * L1 ** 2 / 12, M2 * L2 ** 2 / 12
GRAV, EPS = 9.81, 0.7
KP, KD = 100.0, 20.0
Q_STAR = np.array([0.6, -1.2])
V_PRE = np.array([-2.0, 0.0])
PERIOD, T_END = 0.5, 4.8


def mass(q):
    c2 = math.cos(q[1])
    m22 = M2 * LC2 ** 2 + I2
    m12 = M2 * (LC2 ** 2 + L1 * LC2 * c2) + I2
    m11 = M1 * LC1 ** 2 + I1 + M2 * (L1 ** 2 + LC2 ** 2 + 2 * L1 * LC2 * c2) + I2
    return np.array([[m11, m12], [m12, m22]])


def bias(q, v):
    k = M2 * L1 * LC2
    s2 = math.sin(q[1])
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    return np.array([-k * s2 * (2 * v[0] * v[1] + v[1] ** 2) + (M1 * LC1 + M2 * L1) * GRAV * c1 + M2 * LC2 * GRAV * c12,
                     k * s2 * v[0] ** 2 + M2 * LC2 * GRAV * c12])


def gap(q):
    return L1 * math.sin(q[0]) + L2 * math.sin(q[0] + q[1])


def gap_jacobian(q):
    c12 = math.cos(q[0] + q[1])
    return np.array([L1 * math.cos(q[0]) + L2 * c12, L2 * c12])


def impact(q, v, eps):
    minv_wt = np.linalg.solve(mass(q), gap_jacobian(q))
    return v - (1 + eps) * minv_wt * (gap_jacobian(q) @ v) / (gap_jacobian(q) @ minv_wt)


def quintic():
    v_post = impact(Q_STAR, V_PRE, EPS)
    a0 = np.linalg.solve(mass(Q_STAR), -bias(Q_STAR, v_post))
    a1 = np.linalg.solve(mass(Q_STAR), -bias(Q_STAR, V_PRE))
    T = PERIOD
    A = np.array([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                  [1, T, T ** 2, T ** 3, T ** 4, T ** 5], [0, 1, 2 * T, 3 * T ** 2, 4 * T ** 3, 5 * T ** 4],
                  [0, 0, 2, 6 * T, 12 * T ** 2, 20 * T ** 3]])
    return v_post, [np.linalg.solve(A, [Q_STAR[i], v_post[i], a0[i], Q_STAR[i], V_PRE[i], a1[i]]) for i in range(2)]


V_POST, COEFFS = quintic()


def reference(t, flight):
    tau = t - flight * PERIOD
    q = np.array([sum(c[k] * tau ** k for k in range(6)) for c in COEFFS])
    v = np.array([sum(k * c[k] * tau ** (k - 1) for k in range(1, 6)) for c in COEFFS])
    a = np.array([sum(k * (k - 1) * c[k] * tau ** (k - 2) for k in range(2, 6)) for c in COEFFS])
    return q, v, a


def run(rtol):
    y = np.array([0.62, -1.21, *V_POST])
    t, flight, impacts = 0.0, 0, []

    def rhs(t, y):
        q, v = y[:2], y[2:]
        rq, rv, ra = reference(t, flight)
        M = mass(q)
        u = M @ (ra - KP * (q - rq) - KD * (v - rv)) + bias(q, v)
        return np.concatenate([v, np.linalg.solve(M, u - bias(q, v))])

    def hit(t, y):
        return gap(y[:2])
    hit.terminal, hit.direction = True, -1
    while t < T_END:
        stop = min(T_END, (flight + 1) * PERIOD)
        sol = solve_ivp(rhs, (t, stop), y, method="DOP853", rtol=rtol, atol=rtol, events=hit)
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:  # the plant's impact
            if gap_jacobian(y[:2]) @ y[2:] < 0:
                y[2:] = impact(y[:2], y[2:], EPS)
                impacts.append(t)
            # step off the root so the event does not fire again at once
            continue
        if t < T_END:
            flight += 1  # the reference's impact at (flight) T
    return impacts


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--rtol", type=float, default=1e-10)
    args = parser.parse_args()
    best, impacts = math.inf, []
    for _ in range(args.repeat):
        start = time.perf_counter()
        impacts = run(args.rtol)
        best = min(best, time.perf_counter() - start)
    print(json.dumps({"seconds_per_run": best, "plant_impacts": impacts}))


if __name__ == "__main__":
    main()
