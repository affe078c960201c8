"""examples/compare.py runs and prints the numbers the module gives."""

import os
import subprocess
import sys

import armctl
from conftest import SOURCE_DIR


def test_compare_example_prints_the_runs_settling_times():
    out = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "compare.py"),
                          os.devnull], check=True, capture_output=True, text=True,
                         env=dict(os.environ)).stdout
    runs = armctl.simulate(armctl.load_scenario("thesis"), ["fig3_6a", "fig3_7a"])
    for name, run in runs.items():
        assert f"{name} ({run['controller']}): settling " \
               f"{run['metrics']['norm_settling_time']:.3f} s" in out, out


def test_compare_example_prints_complex_poles_whole():
    out = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "compare.py"),
                          os.devnull], check=True, capture_output=True, text=True,
                         env=dict(os.environ)).stdout
    designs = armctl.design(armctl.load_scenario("thesis"))
    for name in ("lqr1", "pp1"):
        line = next(l for l in out.splitlines() if l.startswith(name + ":"))
        for re, im in designs["controllers"][name]["closed_loop_poles"]:
            re, im = round(re, 2), round(im, 2)
            assert (f"{re:g}{im:+g}j" if im else f"{re:g}") in line, (line, re, im)
