"""Shared fixtures: the armctl package from build/python (PYTHONPATH, set by ctest) and the
numpy peer of the arm from bench/python (independent of armctl's C++ model)."""

import os
import sys

import pytest

SOURCE_DIR = os.environ.get(
    "ARMCTL_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
sys.path.insert(0, os.path.join(SOURCE_DIR, "bench", "python"))

# A non-thesis arm, as a [plant] table and as keyword arguments.
OTHER_ARM = {"m1": 2.5, "m2": 1.7, "l1": 0.8, "l2": 0.6, "lc1": 0.35, "lc2": 0.27, "I1": 0.14,
             "I2": 0.05, "g": 9.81, "d1": 0.4, "d2": 0.9}


@pytest.fixture
def other_arm():
    return dict(OTHER_ARM)


def plant_table(arm):
    return "[plant]\n" + "".join(f"{k} = {v}\n" for k, v in arm.items())
