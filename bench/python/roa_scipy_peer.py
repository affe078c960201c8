#!/usr/bin/python3
"""The peer of `armctl roa`'s measured estimate: the same sampled runs with scipy's solve_ivp.

Reads the arm and the gain through arm_peer.py (its own numpy dynamics) and the initial
states from the samples.csv of `armctl roa --out`, integrates each 3 s run of u = -K x on the
nonlinear arm with solve_ivp (RK45 at armctl's tolerances: rtol 1e-8,
atol 1e-10), classifies it as armctl does (converged: ||x(3 s)|| <= 0.01) and prints the median
time per run and how many outcomes agree with armctl's. Used for BENCHMARKS.md:

    build/bin/armctl roa --only lqr1 --samples 200 --grid 0 --out /tmp/roa
    /usr/bin/python3 bench/python/roa_scipy_peer.py build/bin/armctl lqr1 /tmp/roa/samples.csv

With --check as a fourth argument it exits 1 unless every outcome agrees (the ctest entry
peer.roa_scipy: a second implementation of the dynamics and the integration).
"""

import csv
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from arm_peer import closed_loop, load


def main(armctl, controller, samples_csv):
    plant, K = load(armctl, controller)
    arm = closed_loop(plant, K)

    rows = [r for r in csv.DictReader(open(samples_csv)) if r["controller"] == controller
            and not r["observer"]]
    seconds, agree = [], 0
    for r in rows:
        x0 = [float(r[k]) for k in ("q1", "q2", "dq1", "dq2")]
        t0 = time.perf_counter()
        sol = solve_ivp(arm, (0.0, 3.0), x0, method="RK45", rtol=1e-8, atol=1e-10)
        seconds.append(time.perf_counter() - t0)
        converged = sol.success and np.linalg.norm(sol.y[:, -1]) <= 1e-2
        agree += converged == (r["outcome"] == "converged")
    median = statistics.median(seconds)
    print(f"{controller}: {len(rows)} runs, median {1e3 * median:.2f} ms per run "
          f"(10,000 runs: {1e4 * median:.0f} s on one core); outcomes equal to armctl's: "
          f"{agree}/{len(rows)}")
    return agree == len(rows) and len(rows) > 0


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5) or (len(sys.argv) == 5 and sys.argv[4] != "--check"):
        sys.exit("usage: roa_scipy_peer.py ARMCTL CONTROLLER SAMPLES_CSV [--check]")
    all_agree = main(*sys.argv[1:4])
    sys.exit(0 if all_agree or len(sys.argv) == 4 else 1)
