#!/usr/bin/python3
"""The peer of `armctl robustness`: the same sampled arms with scipy's solve_ivp.

Reads one simulation's rows of the samples.csv of `armctl robustness --out` (a state-feedback
run on the nonlinear plant; the scenario given as for armctl), rebuilds each sampled arm with
arm_peer.py (its own numpy dynamics and payload), integrates the run with solve_ivp (RK45 at
armctl's tolerances, rtol 1e-8, atol 1e-10) and compares the final error norm with armctl's;
prints the median time per run. Used for BENCHMARKS.md:

    build/bin/armctl --scenario S robustness --only SIM --samples 200 --out /tmp/robust
    /usr/bin/python3 bench/python/robustness_scipy_peer.py build/bin/armctl S SIM \\
        /tmp/robust/samples.csv

With --check as a fifth argument it exits 1 unless every final error agrees to 1e-6 (absolute)
plus 1e-4 (relative): the ctest entry peer.robustness_scipy.
"""

import csv
import statistics
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

from arm_peer import closed_loop, load, run_armctl, with_payload


def main(armctl, scenario, simulation, samples_csv):
    spec = next(s for s in tomllib.loads(run_armctl(armctl, "--scenario", scenario, "scenario"))
                ["simulation"] if s["name"] == simulation)
    plant, K = load(armctl, spec["controller"], scenario)
    rows = [r for r in csv.DictReader(open(samples_csv)) if r["simulation"] == simulation]
    fixed = {"simulation", "sample", "status", "success", "settling_time", "iae", "peak_torque",
             "final_error_norm"}
    seconds, agree = [], 0
    for r in rows:
        arm = dict(plant)
        for name in r.keys() - fixed - {"payload"}:
            arm[name] = float(r[name])
        arm = with_payload(arm, float(r.get("payload") or 0.0))
        rhs = closed_loop(arm, K, spec.get("torque_limit"))
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, spec["t_end"]), spec["x0"], method="RK45", rtol=1e-8,
                        atol=1e-10)
        seconds.append(time.perf_counter() - t0)
        error = np.linalg.norm(sol.y[:, -1])
        theirs = float(r["final_error_norm"]) if r["final_error_norm"] else float("nan")
        agree += sol.success and abs(error - theirs) <= 1e-6 + 1e-4 * abs(theirs)
    median = statistics.median(seconds)
    print(f"{simulation}: {len(rows)} runs, median {1e3 * median:.2f} ms per run "
          f"(10,000 runs: {1e4 * median:.0f} s on one core); final errors equal to armctl's: "
          f"{agree}/{len(rows)}")
    return agree == len(rows) and len(rows) > 0


if __name__ == "__main__":
    if len(sys.argv) not in (5, 6) or (len(sys.argv) == 6 and sys.argv[5] != "--check"):
        sys.exit("usage: robustness_scipy_peer.py ARMCTL SCENARIO SIMULATION SAMPLES_CSV [--check]")
    all_agree = main(*sys.argv[1:5])
    sys.exit(0 if all_agree or len(sys.argv) == 5 else 1)
