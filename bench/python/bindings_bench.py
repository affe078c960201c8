"""Speed of the Python module (issue: Python bindings), medians of repeated timings in one
process: forward_dynamics' call overhead (target <= 5 us), the batched form (>= 5 M states/s),
lqr on the thesis's 4 x 4 system against scipy's solve_continuous_are (>= 10x faster).

usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/bindings_bench.py"""

import statistics
import timeit

import numpy as np
import scipy.linalg

import armctl


def median_seconds(stmt, number, repeat=9):
    return statistics.median(timeit.repeat(stmt, number=number, repeat=repeat)) / number


def main():
    p = armctl.ArmParameters()
    x, u = np.array([0.1, 0.2, 0.3, 0.4]), np.array([1.0, 2.0])
    single = median_seconds(lambda: armctl.forward_dynamics(p, x, u), 20000)
    states = np.random.default_rng(0).uniform(-1, 1, (1_000_000, 4))
    torques = np.random.default_rng(1).uniform(-5, 5, (1_000_000, 2))
    batch = median_seconds(lambda: armctl.forward_dynamics(p, states, torques), 3, repeat=7)
    A, B = armctl.linearize(p)
    Q, R = np.diag([1e9, 1e9, 1e3, 1e3]), np.eye(2)

    def scipy_lqr():
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
        return np.linalg.solve(R, B.T @ P)

    ours = median_seconds(lambda: armctl.lqr(A, B, Q, R), 2000)
    theirs = median_seconds(scipy_lqr, 500)
    print(f"forward_dynamics, one state: {single * 1e6:.2f} us per call (target <= 5 us)")
    print(f"forward_dynamics, 1e6 states: {batch * 1e3:.1f} ms, {1e6 / batch / 1e6:.1f} M states/s"
          " (target >= 5 M/s)")
    print(f"lqr 4x4: armctl {ours * 1e6:.1f} us, scipy solve_continuous_are + K "
          f"{theirs * 1e6:.1f} us: {theirs / ours:.1f}x (target >= 10x)")


if __name__ == "__main__":
    main()
