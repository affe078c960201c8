"""Compare two strategies of the thesis from Python: design, simulate, and plot with matplotlib
when it is installed (the example needs it, the module does not).

    PYTHONPATH=build/python /usr/bin/python3 examples/compare.py [OUT.png]
"""

import sys

import numpy as np

import armctl


def main():
    scenario = armctl.load_scenario("thesis")
    designs = armctl.design(scenario)
    for name in ("lqr1", "pp1"):
        K = np.array(designs["controllers"][name]["K"])
        # Each pole comes as [re, im]: print the complex ones as complex numbers.
        poles = np.array(designs["controllers"][name]["closed_loop_poles"])
        poles = np.round(poles[:, 0] + 1j * poles[:, 1], 2)
        print(f"{name}: |K| = {np.linalg.norm(K, 2):.4g}, closed-loop poles "
              f"{', '.join(f'{p.real:g}{p.imag:+g}j' if p.imag else f'{p.real:g}' for p in poles)}")
    runs = armctl.simulate(scenario, ["fig3_6a", "fig3_7a"])  # LQR1 and Kpp1, nonlinear plant
    for name, run in runs.items():
        m = run["metrics"]
        print(f"{name} ({run['controller']}): settling {m['norm_settling_time']:.3f} s, "
              f"peak torque {max(m['peak_torque']):.4g} N m")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (name, run) in zip(axes, runs.items()):
        for i, label in enumerate(["q1 [rad]", "q2 [rad]", "dq1 [rad/s]", "dq2 [rad/s]"]):
            ax.plot(run["t"], run["x"][:, i], label=label)
        ax.set_title(f"{name}: {run['controller']}, {run['plant']} plant")
        ax.set_xlabel("time [s]")
        ax.grid(True)
    axes[0].legend()
    out = sys.argv[1] if len(sys.argv) > 1 else "compare.png"
    fig.savefig(out, dpi=100)
    print(f"plot: {out}")


if __name__ == "__main__":
    main()
