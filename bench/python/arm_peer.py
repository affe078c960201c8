"""The arm and a linear state feedback written again in numpy, for the scipy peers of armctl's
studies (roa_scipy_peer.py, robustness_scipy_peer.py): independent of armctl's C++ model.

The plant comes from `armctl scenario` (the resolved TOML), the gain from `armctl design
--json`. Equations: M(q) qdd + C(q, qd) qd + D qd + G(q) = u with the thesis's M, C, G (upright
at q = 0, gravity destabilising), u = -K x about upright."""

import json
import subprocess
import tomllib

import numpy as np


def run_armctl(armctl, *args):
    return subprocess.run([armctl, *args], check=True, capture_output=True, text=True).stdout


def load(armctl, controller, scenario=None):
    """(plant parameters as a dict, K as a 2x4 array) of `controller`."""
    prefix = ["--scenario", scenario] if scenario else []
    plant = tomllib.loads(run_armctl(armctl, *prefix, "scenario"))["plant"]
    design = json.loads(run_armctl(armctl, *prefix, "design", "--json", "--only", controller))
    return plant, np.array(design["controllers"][controller]["K"])


def with_payload(p, mass):
    """A point mass at the tip of link 2 folded into link 2 (as [plant] payload does)."""
    if mass == 0.0:
        return dict(p)
    out = dict(p)
    out["m2"] = p["m2"] + mass
    out["lc2"] = (p["m2"] * p["lc2"] + mass * p["l2"]) / out["m2"]
    out["I2"] = (p["I2"] + p["m2"] * (p["lc2"] - out["lc2"]) ** 2
                 + mass * (p["l2"] - out["lc2"]) ** 2)
    return out


def forward_dynamics(p, x, u):
    """x' = f(x, u) of the arm `p` (a dict of [plant] keys): x = [q1, q2, qd1, qd2], u (2,)."""
    a = p["m1"] * p["lc1"] ** 2 + p["m2"] * (p["l1"] ** 2 + p["lc2"] ** 2) + p["I1"] + p["I2"]
    b = p["m2"] * p["l1"] * p["lc2"]
    d = p["m2"] * p["lc2"] ** 2 + p["I2"]
    g1 = (p["m1"] * p["lc1"] + p["m2"] * p["l1"]) * p["g"]
    g2 = p["m2"] * p["lc2"] * p["g"]
    q1, q2, w1, w2 = x
    s1, s2, c2, s12 = np.sin(q1), np.sin(q2), np.cos(q2), np.sin(q1 + q2)
    m11, m12 = a + 2 * b * c2, d + b * c2
    r1 = u[0] + b * s2 * (2 * w1 * w2 + w2 * w2) - p["d1"] * w1 + g1 * s1 + g2 * s12
    r2 = u[1] - b * s2 * w1 * w1 - p["d2"] * w2 + g2 * s12
    det = m11 * d - m12 * m12
    return [w1, w2, (d * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det]


def closed_loop(p, K, torque_limit=None):
    """x' = f(x, -K x) on the arm `p`, the torque clipped to +-torque_limit when given."""
    limit = None if torque_limit is None else np.asarray(torque_limit, dtype=float)

    def rhs(_, x):
        u = -K @ x
        if limit is not None:
            u = np.clip(u, -limit, limit)
        return forward_dynamics(p, x, u)

    return rhs
