#!/usr/bin/python3
"""The peer of `armctl roa`'s measured estimate: the same sampled runs with scipy's solve_ivp.

Reads the arm from `armctl scenario` (the resolved TOML), the gain from `armctl design --json`
and the initial states from the samples.csv of `armctl roa --out`, integrates each 3 s run of
u = -K x on the nonlinear arm with solve_ivp (RK45 at armctl's tolerances: rtol 1e-8,
atol 1e-10), classifies it as armctl does (converged: ||x(3 s)|| <= 0.01) and prints the median
time per run and how many outcomes agree with armctl's. Used for BENCHMARKS.md:

    build/bin/armctl roa --only lqr1 --samples 200 --grid 0 --out /tmp/roa
    /usr/bin/python3 bench/python/roa_scipy_peer.py build/bin/armctl lqr1 /tmp/roa/samples.csv

With --check as a fourth argument it exits 1 unless every outcome agrees (the ctest entry
peer.roa_scipy: a second implementation of the dynamics and the integration).
"""

import csv
import json
import statistics
import subprocess
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp


def main(armctl, controller, samples_csv):
    scenario = tomllib.loads(subprocess.run([armctl, "scenario"], check=True,
                                            capture_output=True, text=True).stdout)
    p = scenario["plant"]
    design = json.loads(subprocess.run([armctl, "design", "--json", "--only", controller],
                                       check=True, capture_output=True, text=True).stdout)
    K = np.array(design["controllers"][controller]["K"])
    a = p["m1"] * p["lc1"] ** 2 + p["m2"] * (p["l1"] ** 2 + p["lc2"] ** 2) + p["I1"] + p["I2"]
    b = p["m2"] * p["l1"] * p["lc2"]
    d = p["m2"] * p["lc2"] ** 2 + p["I2"]
    g1 = (p["m1"] * p["lc1"] + p["m2"] * p["l1"]) * p["g"]
    g2 = p["m2"] * p["lc2"] * p["g"]

    def arm(_, x):
        q1, q2, w1, w2 = x
        u = -K @ x
        s1, s2, c2, s12 = np.sin(q1), np.sin(q2), np.cos(q2), np.sin(q1 + q2)
        m11, m12 = a + 2 * b * c2, d + b * c2
        r1 = u[0] + b * s2 * (2 * w1 * w2 + w2 * w2) - p["d1"] * w1 + g1 * s1 + g2 * s12
        r2 = u[1] - b * s2 * w1 * w1 - p["d2"] * w2 + g2 * s12
        det = m11 * d - m12 * m12
        return [w1, w2, (d * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det]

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
