"""Benchmark: a Python law in a sweep with threads=1 and threads=2.

Each call of a Python law takes the GIL, so two threads can only take turns; before the fix
they also fought over it (36 points: 0.14 s on one thread, 9.6 s on two, 8.4 s of it system
time). sweep() now runs such a law on one thread and warns. Prints the best-of-3 wall time of
each and the ratio threads=2 / threads=1, which must stay <= 1.1 (equal up to noise).

  PYTHONPATH=build/python python3 bench/python_law_threads.py
"""
import time
import warnings

import hytrack


def control(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode, params):
    return -f_x + u_ff + f_r - params["kp"] * (x1 - r1) - params["kd"] * (x2 - r2)


def best_of(n, threads):
    best = float("inf")
    for _ in range(n):
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            hytrack.sweep(axes={"x1_0": (0, 5, 6), "x2_0": (-5, 15, 6)}, controllers=["mine"],
                          laws={"mine": {"control": control}}, threads=threads)
        best = min(best, time.perf_counter() - start)
    return best


if __name__ == "__main__":
    one = best_of(3, 1)
    two = best_of(3, 2)
    print(f"36 points of a Python law: threads=1 {one:.3f} s, threads=2 {two:.3f} s, ratio {two / one:.2f}")
    raise SystemExit(0 if two / one <= 1.1 else 1)
