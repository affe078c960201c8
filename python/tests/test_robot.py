"""armctl.load_robot against an independent numpy model: the URDF parsed here with
xml.etree and its inverse dynamics by the classic vector Newton-Euler recursion in the base
frame (Luh, Walker and Paul), not armctl's spatial algorithms; and the properties the other
methods must have."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armctl
from conftest import SOURCE_DIR

ARMS = os.path.join(SOURCE_DIR, "scenarios", "arms")


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_angle(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def floats(text, default="0 0 0"):
    return np.array([float(v) for v in (text or default).split()])


def read_chain(path):
    """The moving joints of a serial URDF in order: placement, axis, damping, link inertia (in
    the joint frame; fixed joints at the tip carry no mass in the shipped arms)."""
    root = ET.parse(path).getroot()
    links = {l.get("name"): l for l in root.findall("link")}
    joints = [j for j in root.findall("joint") if j.get("type") != "fixed"]
    chain = []
    for j in joints:
        origin = j.find("origin")
        inertial = links[j.find("child").get("link")].find("inertial")
        io = inertial.find("origin")
        i = inertial.find("inertia").attrib
        inertia = np.array([[float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
                            [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
                            [float(i["ixz"]), float(i["iyz"]), float(i["izz"])]])
        ri = rpy_matrix(*floats(io.get("rpy") if io is not None else None))
        dynamics = j.find("dynamics")
        chain.append({
            "R": rpy_matrix(*floats(origin.get("rpy"))), "p": floats(origin.get("xyz")),
            "axis": floats(j.find("axis").get("xyz")) / np.linalg.norm(floats(j.find("axis").get("xyz"))),
            "damping": float(dynamics.get("damping", 0)) if dynamics is not None else 0.0,
            "m": float(inertial.find("mass").get("value")),
            "c": floats(io.get("xyz") if io is not None else None),
            "I": ri @ inertia @ ri.T,
        })
    return chain


def newton_euler(chain, q, qd, qdd, g=np.array([0, 0, -9.81])):
    """Joint torques by the vector recursion in base-frame coordinates."""
    n = len(chain)
    R, p = np.eye(3), np.zeros(3)
    w, dw, a = np.zeros(3), np.zeros(3), -g  # angular velocity, acceleration, origin's acceleration
    frames = []
    for i, j in enumerate(chain):
        p_new = p + R @ j["p"]
        R_new = R @ j["R"] @ axis_angle(j["axis"], q[i])
        z = R_new @ j["axis"]
        w_new = w + z * qd[i]
        dw_new = dw + z * qdd[i] + np.cross(w, z * qd[i])
        r = p_new - p
        a = a + np.cross(dw, r) + np.cross(w, np.cross(w, r))  # the new origin's acceleration
        c = R_new @ j["c"]
        ac = a + np.cross(dw_new, c) + np.cross(w_new, np.cross(w_new, c))
        Iw = R_new @ j["I"] @ R_new.T
        F = j["m"] * ac
        N = Iw @ dw_new + np.cross(w_new, Iw @ w_new)
        frames.append((p_new, z, c, F, N))
        R, p, w, dw = R_new, p_new, w_new, dw_new
    tau = np.zeros(n)
    f, nm = np.zeros(3), np.zeros(3)  # force and moment from the child, about the child's origin
    for i in reversed(range(n)):
        p_i, z, c, F, N = frames[i]
        child = frames[i + 1][0] if i + 1 < n else p_i
        nm = N + np.cross(c, F) + nm + np.cross(child - p_i, f)
        f = F + f
        tau[i] = z @ nm + chain[i]["damping"] * qd[i]
    return tau


@pytest.mark.parametrize("name", ["panda.urdf", "planar3.urdf", "thesis_arm.urdf"])
def test_inverse_dynamics_matches_the_numpy_newton_euler(name):
    robot = armctl.load_robot(os.path.join(ARMS, name))
    chain = read_chain(os.path.join(ARMS, name))
    assert robot.nq == len(chain)
    rng = np.random.default_rng(3)
    for _ in range(50):
        q, qd, qdd = (rng.uniform(-2, 2, robot.nq) for _ in range(3))
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd),
                                   newton_euler(chain, q, qd, qdd), rtol=1e-10, atol=1e-10)


def test_the_other_methods_agree_with_inverse_dynamics():
    robot = armctl.load_robot(os.path.join(ARMS, "panda.urdf"))
    assert robot.joint_names[0] == "panda_joint1" and len(robot.joint_names) == 7
    assert robot.effort_limit == [87.0] * 4 + [12.0] * 3
    rng = np.random.default_rng(5)
    q, v, tau = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7), rng.uniform(-5, 5, 7)
    M = robot.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    qdd = robot.forward_dynamics(q, v, tau)
    np.testing.assert_allclose(robot.inverse_dynamics(q, v, qdd), tau, atol=1e-10)
    zero = np.zeros(7)
    np.testing.assert_allclose(robot.gravity(q), robot.inverse_dynamics(q, zero, zero), atol=0)
    bias = robot.inverse_dynamics(q, v, zero) - robot.gravity(q) - robot.damping * v
    np.testing.assert_allclose(robot.coriolis(q, v) @ v, bias, atol=1e-12)
    # linearize: the central differences of forward dynamics about the held configuration.
    A, B = robot.linearize(q)
    assert A.shape == (14, 14) and B.shape == (14, 7)
    g = robot.gravity(q)
    h = 1e-6
    for k in range(7):
        e = np.eye(7)[k] * h
        dq = (robot.forward_dynamics(q + e, zero, g) - robot.forward_dynamics(q - e, zero, g)) / (2 * h)
        np.testing.assert_allclose(A[7:, k], dq, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(B[7:], np.linalg.inv(M), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(robot.regressor(q, v, qdd) @ robot.dynamic_parameters, tau,
                               atol=1e-10)
    origins, rotations = robot.frames(np.zeros(7))
    assert origins.shape == (7, 3) and len(rotations) == 7


def test_the_thesis_arm_file_is_the_two_link_model():
    robot = armctl.load_robot(os.path.join(ARMS, "thesis_arm.urdf"))
    A, B = robot.linearize([0.3, -0.4])
    A2, B2 = armctl.linearize(armctl.ArmParameters(), [0.3, -0.4])
    np.testing.assert_allclose(A, A2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(B, B2, rtol=1e-12, atol=1e-12)


def test_bad_input_is_a_value_error_naming_it(tmp_path):
    robot = armctl.load_robot(os.path.join(ARMS, "planar3.urdf"))
    with pytest.raises(ValueError, match="^q: expected an array of shape \\(3,\\)"):
        robot.mass_matrix([0.0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        robot.gravity([0.0, np.nan, 1.0])
    with pytest.raises(TypeError, match="real numbers"):
        robot.gravity(["a", "b", "c"])
    with pytest.raises(ValueError, match="neither a URDF"):
        armctl.load_robot(os.path.join(ARMS, "planar3.txt"))
    bad = tmp_path / "arm.urdf"
    bad.write_text('<robot name="r"><link name="a"/></robot>')
    with pytest.raises(ValueError, match="no moving joint"):
        armctl.load_robot(str(bad))
    with pytest.raises(ValueError, match="cannot read"):
        armctl.load_robot(str(tmp_path / "missing.urdf"))


def test_the_cli_gives_the_same_numbers():
    import json
    import subprocess
    from test_scenario import CLI
    path = os.path.join(ARMS, "panda.urdf")
    q0 = [0.1, -0.7, 0.2, -2.2, 0.1, 1.5, 0.6]
    out = subprocess.run([CLI, "robot", path, "--json", "--at", ",".join(map(str, q0))],
                         capture_output=True, text=True, check=True)
    cli = json.loads(out.stdout)
    robot = armctl.load_robot(path)
    A, B = robot.linearize(q0)
    np.testing.assert_array_equal(np.array(cli["A"]), A)
    np.testing.assert_array_equal(np.array(cli["B"]), B)
    np.testing.assert_array_equal(np.array(cli["M"]), robot.mass_matrix(q0))
    np.testing.assert_array_equal(np.array(cli["u0"]), robot.gravity(q0))
    assert [j["name"] for j in cli["joints"]] == robot.joint_names
    # The base parameters: 43 inertial combinations and the 7 dampings, the rank of the
    # regressor stacked here over random motions.
    rng = np.random.default_rng(9)
    W = np.vstack([robot.regressor(rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 7),
                                   rng.uniform(-5, 5, 7)) for _ in range(200)])
    s = np.linalg.svd(W, compute_uv=False)
    assert cli["base_parameters"]["count"] == int(np.sum(s > 1e-9 * s[0])) == 50


def test_a_robot_scenario_designs_and_runs_as_the_cli():
    """scenarios/panda.toml through Python: K of 7 rows and 14 columns, the same as `armctl
    design --json`; its runs with x of 14 columns, the linear gain's law u = u0 - K (x - x0) at
    the first sample; its regions, robustness and sample periods as the CLI's."""
    import json
    import subprocess
    from test_scenario import CLI
    path = os.path.join(SOURCE_DIR, "scenarios", "panda.toml")
    scenario = armctl.load_scenario(path)
    designs = armctl.design(scenario)
    out = subprocess.run([CLI, "--scenario", path, "design", "--json"], capture_output=True,
                         text=True, check=True)
    cli = json.loads(out.stdout)
    K = np.array(designs["controllers"]["lqr"]["K"])
    assert K.shape == (7, 14)
    np.testing.assert_array_equal(K, np.array(cli["controllers"]["lqr"]["K"]))
    runs = armctl.simulate(scenario, "lqr_nonlinear")
    run = runs["lqr_nonlinear"]
    assert run["status"] == "ok"
    assert run["x"].shape[1] == 14 and run["u"].shape[1] == 7
    robot = armctl.load_robot(os.path.join(ARMS, "panda.urdf"))
    q_star = np.array(designs["controllers"]["lqr"]["at"])
    x_star = np.concatenate([q_star, np.zeros(7)])
    u0 = robot.gravity(q_star) - K @ (run["x"][0] - x_star)
    np.testing.assert_allclose(run["u"][0], u0, rtol=1e-12, atol=1e-9)
    regions = armctl.roa(scenario, samples=20, only="lqr")
    assert regions["lqr"]["certified"] is None and "2-link" in regions["lqr"]["reason"]
    assert regions["lqr"]["sampled"]["samples"] == 20 and len(regions["lqr"]["center"]) == 14
    ours = armctl.robustness(scenario, only="lqr_nonlinear", samples=3, search_runs=0)
    theirs = json.loads(subprocess.run(
        [CLI, "--scenario", path, "robustness", "--only", "lqr_nonlinear", "--samples", "3",
         "--search-runs", "0", "--json"], capture_output=True, text=True, check=True).stdout)
    from test_studies import without_timings
    assert without_timings(ours) == without_timings(theirs["robustness"])
    assert ours["lqr_nonlinear"]["samples"] == 3
    assert set(ours["lqr_nonlinear"]["worst"]["parameters"]) == {
        "link2.mass", "link4.mass", "link6.mass", "link7.mass", "payload"}
    periods = armctl.sampling(scenario, only="lqr")
    theirs = json.loads(subprocess.run(
        [CLI, "--scenario", path, "sampling", "--only", "lqr", "--json"], capture_output=True,
        text=True, check=True).stdout)
    assert without_timings(periods) == without_timings(theirs["sampling"])
    assert periods["lqr"]["max_stable_sample_time"] > 0
