#!/usr/bin/python3
"""SciPy baseline for hytrack-bench: the paper's closed-loop scenario (Section V) as a plain
solve_ivp (DOP853) event loop with mode locking, at the same tolerances as BM_PaperScenario.

Same semantics as hytrack: extended state q = (r1, r2, x1, x2) integrated together; impacts are
terminal events on r1 and x1 (direction -1) followed by the jump maps (6b)/(6c); the controller's
mode is frozen per segment and its switching functions r2, V_b - V_a, V_c - V_a are terminal
events; the feedforward (14) switches at breakpoints t = 3k and 3k + 2, which end segments; plant
impacts accumulate when the next bounce would rise at most 1e-6 (then the plant sticks until
f + u > 0). Prints one JSON object: seconds per run and the impact times for each law.

Usage: /usr/bin/python3 bench/scipy_baseline.py [--repeat N] [--rtol R] [--laws pd,ideal,dissipative]
"""
import argparse
import json
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

G, EPS, V = 10.0, 0.5, 5.0
T = V / (EPS * G) * (1 + 1 / EPS)  # period 3
T_APEX = V / (G * EPS ** 2)        # 2
KP, KD = 0.2, 0.4
P = np.array([[1.25, 1.25], [1.25, 3.75]])
ZENO_HEIGHT = 1e-6


def uff(piece):
    return (1 - EPS ** 2) * G if piece == 0 else 0.0


def piece_at(t0, t1):
    tau = math.fmod(0.5 * (t0 + t1), T)
    return 0 if tau < T_APEX else 1


def next_breakpoint(t):
    k = math.floor(t / T)
    for base in (k * T, (k + 1) * T, (k + 2) * T):
        for b in (base, base + T_APEX):
            if b > t + 1e-12:
                return b
    return math.inf


def vp(e):
    return e @ P @ e


class Law:
    def __init__(self, name):
        self.name = name
        self.eps = 1.0 if name == "ideal" else EPS
        self.switching = name != "pd"

    def switching_functions(self, r, x):
        va = vp(x - r)
        return [r[1], vp(x + r / self.eps) - va, vp(x / self.eps + r) - va]

    def mode_from_signs(self, s):
        if not self.switching:
            return 0
        if s[0] >= 0:
            return 0 if s[1] >= 0 else 1
        return 0 if s[2] >= 0 else 2

    def watched(self, signs):
        if not self.switching:
            return []
        return [0, 1] if signs[0] >= 0 else [0, 2]

    def control(self, r, x, u_ff, mode):
        fr = fx = -G
        acc = u_ff + fr
        e = self.eps
        if mode == 1:
            ee = x + r / e
            return -fx - acc / e - (KP * ee[0] + KD * ee[1])
        if mode == 2:
            ee = x + e * r
            return -fx - e * acc - (KP * ee[0] + KD * ee[1])
        ee = x - r
        return -fx + acc - (KP * ee[0] + KD * ee[1])


def simulate(law, t_end=30.0, rtol=1e-10, atol=1e-10):
    t = 0.0
    q = np.array([0.0, V, 2.0, 10.0])
    stuck = False
    ref_impacts, plant_impacts = [], []
    signs = None
    while t < t_end - 1e-12:
        stop = min(t_end, next_breakpoint(t))
        piece = piece_at(t, stop)
        u_ff = uff(piece)
        r, x = q[:2], q[2:]
        s = law.switching_functions(r, x)
        if signs is None:
            signs = [1 if v >= 0 else -1 for v in s]
        mode = law.mode_from_signs(signs)
        # As hytrack (and CVODE) do: a function at zero at the segment start takes the sign it has
        # just after it along the flow, and cannot fire at the start itself.
        t_start, h = t, 1e-7
        near_zero = [abs(v) < 1e-9 for v in s]
        if any(near_zero):
            u0 = law.control(r, x, u_ff, mode)
            ahead = q + h * np.array([r[1], -G + u_ff, x[1], -G + u0])
            sa = law.switching_functions(ahead[:2], ahead[2:])
            for i, z in enumerate(near_zero):
                if z:
                    signs[i] = 1 if sa[i] >= 0 else -1
            mode = law.mode_from_signs(signs)

        def rhs(_t, y):
            rr, xx = y[:2], y[2:]
            u = law.control(rr, xx, u_ff, mode)
            dx = [0.0, 0.0] if stuck else [xx[1], -G + u]
            return [rr[1], -G + u_ff, dx[0], dx[1]]

        events = []

        r_at_zero, x_at_zero = q[0] == 0.0, q[2] == 0.0

        def ev_r(tt, y):
            return 1.0 if r_at_zero and tt < t_start + h else y[0]
        ev_r.terminal, ev_r.direction = True, -1
        events.append(ev_r)
        if stuck:
            def ev_lift(_t, y):
                return -G + law.control(y[:2], y[2:], u_ff, mode)
            ev_lift.terminal, ev_lift.direction = True, 1
            events.append(ev_lift)
        else:
            def ev_x(tt, y):
                return 1.0 if x_at_zero and tt < t_start + h else y[2]
            ev_x.terminal, ev_x.direction = True, -1
            events.append(ev_x)
        for i in law.watched(signs):
            def ev_s(tt, y, i=i):
                if near_zero[i] and tt < t_start + h:
                    return float(signs[i])
                return law.switching_functions(y[:2], y[2:])[i]
            ev_s.terminal, ev_s.direction = True, 0
            events.append(ev_s)
        sol = solve_ivp(rhs, (t, stop), q, method="DOP853", rtol=rtol, atol=atol, events=events)
        t, q = sol.t[-1], sol.y[:, -1].copy()
        if sol.status != 1:  # reached the stop time: a breakpoint
            continue
        fired = [k for k, te in enumerate(sol.t_events) if len(te) > 0]
        names = ["r"] + (["lift"] if stuck else ["x"]) + [f"s{i}" for i in law.watched(signs)]
        jumped = False
        old_signs = list(signs)
        for k in fired:
            name = names[k]
            if name == "r":
                q[0], q[1] = 0.0, -EPS * q[1]
                ref_impacts.append(t)
                jumped = True
            elif name == "x":
                q[2], q[3] = 0.0, -EPS * q[3]
                plant_impacts.append(t)
                jumped = True
            elif name == "lift":
                stuck = False
            else:
                i = int(name[1])
                sv = law.switching_functions(q[:2], q[2:])
                signs = [1 if v >= 0 else -1 for v in sv]
                signs[i] = -old_signs[i]  # the fired function takes the sign it crossed to
        if jumped:
            sv = law.switching_functions(q[:2], q[2:])
            signs = [1 if v >= 0 else -1 for v in sv]
            if "x" in [names[k] for k in fired]:
                m = law.mode_from_signs(signs)
                a = -G + law.control(q[:2], q[2:], u_ff, m)
                if a < 0 and q[3] ** 2 <= 2 * (-a) * ZENO_HEIGHT:
                    q[2], q[3] = 0.0, 0.0
                    stuck = True
    return ref_impacts, plant_impacts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--laws", default="pd,ideal,dissipative")
    args = ap.parse_args()
    out = {"method": "DOP853", "rtol": args.rtol, "atol": args.rtol, "t_end": 30.0, "laws": {}}
    for name in args.laws.split(","):
        law = Law(name)
        best = math.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            ref, plant = simulate(law, rtol=args.rtol, atol=args.rtol)
            best = min(best, time.perf_counter() - t0)
        out["laws"][name] = {"seconds_per_run": best, "reference_impacts": ref, "plant_impacts": plant}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
