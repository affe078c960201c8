#!/usr/bin/python3
"""The studies over MPI ranks against one process (BENCHMARKS.md: studies over MPI).

Times whole `armctl` runs, each configuration `--repeat` times interleaved with the others
(so that a drift of the machine's speed hits each alike), and prints the medians and the
per-sample cost of each against the threaded one-process run:

  threads   one process, --threads N (today's path)
  ranks     mpirun -np N, --threads 1 per rank (the MPI path)
  alone     one process, --threads 1 (the base of the scaling)

Usage: bench/mpi/mpi_scaling.py [--cli build/bin/armctl] [--samples 10000] [--ranks 2]
"""

import argparse
import os
import statistics
import subprocess
import sys
import time


def run(command):
    t0 = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        sys.exit(f"failed ({done.returncode}): {' '.join(command)}\n{done.stderr}")
    return seconds


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", default=os.path.join(root, "build", "bin", "armctl"))
    parser.add_argument("--scenario", default=os.path.join(root, "scenarios", "robustness.toml"))
    parser.add_argument("--samples", type=int, default=10000)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    study = [args.cli, "--scenario", args.scenario, "robustness", "--samples", str(args.samples)]
    mpirun = ["mpirun", "-np", str(args.ranks), "--oversubscribe", "--mca", "btl", "self,vader"]
    if os.geteuid() == 0:
        mpirun.append("--allow-run-as-root")
    configs = {
        "alone": study + ["--threads", "1"],
        "threads": study + ["--threads", str(args.ranks)],
        "ranks": mpirun + study + ["--threads", "1"],
    }
    times = {name: [] for name in configs}
    for _ in range(args.repeat):
        for name, command in configs.items():
            times[name].append(run(command))
    runs = 4 * args.samples  # robustness.toml: four simulations on every arm
    base = statistics.median(times["threads"])
    print(f"{args.samples} arms x 4 simulations, {args.ranks} ranks or threads, "
          f"medians of {args.repeat} runs")
    for name in configs:
        m = statistics.median(times[name])
        print(f"  {name:8s} {m:8.2f} s  {1e6 * m / runs:8.1f} us per run  "
              f"{100.0 * (m / base - 1.0):+6.1f} % against threads  "
              f"(all: {', '.join(f'{t:.2f}' for t in times[name])})")
    alone = statistics.median(times["alone"])
    print(f"  speed-up over one thread: threads {alone / base:.2f}x, "
          f"ranks {alone / statistics.median(times['ranks']):.2f}x")


if __name__ == "__main__":
    main()
