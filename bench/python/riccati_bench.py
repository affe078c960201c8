"""Riccati solvers against scipy in one process (issue: numerical core): medians of repeated
timings of armctl.dlqr / armctl.lqr and scipy's solve_discrete_are / solve_continuous_are on the
same matrices (the gain included on both sides: K from P by one solve for scipy), for the
thesis's 4 x 4 CARE and random systems of n = 100 states, m = 10 inputs.

usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/riccati_bench.py"""

import statistics
import timeit

import numpy as np
import scipy.linalg

import armctl


def median_seconds(fn, number, repeat=7):
    return statistics.median(timeit.repeat(fn, number=number, repeat=repeat)) / number


def scipy_dlqr(A, B, Q, R):
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    return np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)


def scipy_lqr(A, B, Q, R):
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P)


def random_system(n, m, seed):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, n)) * 1.5 / np.sqrt(n), rng.standard_normal((n, m))


def main():
    rows = []
    A, B = armctl.linearize(armctl.ArmParameters())
    Q, R = np.diag(1e9 * np.array([1, 1, 1e-6, 1e-6])), np.eye(2)
    rows.append(("CARE + K, thesis Klqr1 (n = 4)", lambda: armctl.lqr(A, B, Q, R),
                 lambda: scipy_lqr(A, B, Q, R), 2000))
    for seed in (1, 2):
        An, Bn = random_system(100, 10, seed)
        In, Im = np.eye(100), np.eye(10)
        assert armctl.dlqr(An, Bn, In, Im).ok
        rows.append((f"DARE + K, random n = 100, m = 10 (seed {seed})",
                     lambda An=An, Bn=Bn: armctl.dlqr(An, Bn, In, Im),
                     lambda An=An, Bn=Bn: scipy_dlqr(An, Bn, In, Im), 5))
        rows.append((f"CARE + K, random n = 100, m = 10 (seed {seed})",
                     lambda An=An, Bn=Bn: armctl.lqr(An, Bn, In, Im),
                     lambda An=An, Bn=Bn: scipy_lqr(An, Bn, In, Im), 5))
    print("| case | armctl | scipy | ratio |")
    print("| --- | ---: | ---: | ---: |")
    for name, ours, theirs, number in rows:
        a, s = median_seconds(ours, number), median_seconds(theirs, number)
        unit, scale = ("us", 1e6) if a < 1e-3 else ("ms", 1e3)
        print(f"| {name} | {a * scale:.1f} {unit} | {s * scale:.1f} {unit} | {s / a:.2f}x |")


if __name__ == "__main__":
    main()
