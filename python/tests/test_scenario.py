"""Scenarios from Python: simulations against scipy's solve_ivp on a non-thesis arm, designs
equal to the CLI's, bad input named, the GIL released, the PDC's certificate re-checked."""

import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest
import scipy.integrate

import armctl
import arm_peer
from conftest import SOURCE_DIR, plant_table

CLI = os.environ.get("ARMCTL_CLI", os.path.join(SOURCE_DIR, "build", "bin", "armctl"))


def scenario_text(arm):
    return (f'name = "bench-arm"\n{plant_table(arm)}'
            '[[controller]]\nname = "k"\ntype = "lqr"\nQ = [100, 100, 1, 1]\nR = [1, 1]\n'
            '[[observer]]\nname = "o"\ntype = "place"\npoles = [-30, -31, -32, -33]\n'
            '[[simulation]]\nname = "run"\ncontroller = "k"\nx0 = [0.4, -0.3, 0.5, 0]\n'
            't_end = 3.0\nrel_tol = 1e-11\nabs_tol = 1e-12\n'
            '[[simulation]]\nname = "observed"\ncontroller = "k"\nobserver = "o"\n'
            'x0 = [0.2, 0.1, 0, 0]\nt_end = 1.0\n')


def test_simulate_matches_solve_ivp_on_another_arm(other_arm):
    s = armctl.load_scenario(scenario_text(other_arm))
    K = np.array(armctl.design(s)["controllers"]["k"]["K"])
    runs = armctl.simulate(s, "run")
    r = runs["run"]
    assert r["status"] == "ok"
    t, x = r["t"], r["x"]
    assert t.shape == (3001,) and x.shape == (3001, 4) and r["u"].shape == (3001, 2)
    ref = scipy.integrate.solve_ivp(arm_peer.closed_loop(other_arm, K), (0, 3.0), x[0],
                                    t_eval=t, rtol=1e-10, atol=1e-12, method="DOP853")
    assert ref.success
    assert np.max(np.abs(ref.y.T - x)) <= 1e-6, np.max(np.abs(ref.y.T - x))
    np.testing.assert_allclose(r["u"], -(K @ x.T).T, rtol=1e-9, atol=1e-9)
    assert "xhat" not in r


def test_observer_runs_return_the_estimate(other_arm):
    s = armctl.load_scenario(scenario_text(other_arm))
    r = armctl.simulate(s, ["observed"])["observed"]
    assert r["xhat"].shape == r["x"].shape
    np.testing.assert_array_equal(r["xhat"][0], np.zeros(4))
    # A Luenberger observer of the linearisation on the nonlinear arm: the error falls by
    # three orders of magnitude in 1 s, not to zero.
    initial = np.linalg.norm(r["x"][0] - r["xhat"][0])
    assert np.linalg.norm(r["x"][-1] - r["xhat"][-1]) < 1e-3 * initial
    assert r["metrics"]["estimation_settling_time"] is not None


def test_design_is_the_clis_json(tmp_path, other_arm):
    path = tmp_path / "arm.toml"
    path.write_text(scenario_text(other_arm))
    ours = armctl.design(armctl.load_scenario(str(path)))
    cli = json.loads(subprocess.run([CLI, "--scenario", str(path), "design", "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    assert ours == cli


def test_bad_scenarios_raise_the_clis_message(tmp_path, other_arm):
    bad = scenario_text(other_arm).replace("m1 = 2.5", "m1 = -2.5")
    with pytest.raises(ValueError, match=r"plant\.m1.*must be > 0"):
        armctl.load_scenario(bad)
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    with pytest.raises(ValueError) as err:
        armctl.load_scenario(str(path))
    cli = subprocess.run([CLI, "--scenario", str(path), "design"], capture_output=True, text=True)
    assert cli.returncode == 2
    assert str(err.value) in cli.stderr, (str(err.value), cli.stderr)
    with pytest.raises(ValueError, match="no such file|cannot"):
        armctl.load_scenario(str(tmp_path / "missing.toml"))
    with pytest.raises(ValueError, match="no simulation named 'nope'"):
        armctl.simulate(armctl.load_scenario(scenario_text(other_arm)), "nope")


def test_simulate_releases_the_gil(other_arm):
    s = armctl.load_scenario(scenario_text(other_arm).replace("t_end = 3.0", "t_end = 900.0"))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    t0 = time.perf_counter()
    armctl.simulate(s, "run", threads=1)
    t1 = time.perf_counter()
    done.set()
    counter.join()
    during = [t for t in ticks if t0 < t < t1]
    # With the GIL held the counter could not run while the simulation did (a tick or two at
    # the edges at most); released, it ticks throughout (every ms on an idle machine).
    assert t1 - t0 > 0.05, t1 - t0
    assert len(during) >= 10, (t1 - t0, len(during))


def test_pdc_design_certificate_holds_at_every_vertex(other_arm):
    p = armctl.ArmParameters(**other_arm)
    model = armctl.ts_model(p, [0.4, 0.4, 2.0, 2.0], kind="exact")
    assert model.rules == 16 and len(model.vertices) == 16
    h = model.weights([0.1, -0.2, 0.3, 0.0])
    assert h.shape == (16,) and abs(h.sum() - 1) < 1e-12 and h.min() >= 0
    d = armctl.pdc_design(model, decay=0.5, input_bound=200.0, x0=[0.3, 0.3, 0, 0])
    assert d.ok and d.status == "feasible", d.message
    P = d.P
    for (A, B), F in zip(model.vertices, d.F):
        Acl = A - B @ F
        assert np.max(np.linalg.eigvalsh(Acl.T @ P + P @ Acl + 2 * 0.5 * P)) < 1e-8
    with pytest.raises(ValueError, match="kind"):
        armctl.ts_model(p, [0.4, 0.4, 2.0, 2.0], kind="other")
    with pytest.raises(ValueError, match="decay"):
        armctl.pdc_design(model, decay=-1.0)
    with pytest.raises(ValueError, match=r"^box: expected an array of shape \(4,\), got shape \(3,\)"):
        armctl.ts_model(p, [0.4, 0.4, 2.0])
    with pytest.raises(ValueError, match=r"^x0: expected"):
        armctl.pdc_design(model, decay=0.5, input_bound=200.0, x0=[0.3, 0.3])
    with pytest.raises(ValueError, match=r"box\[1\]|q2|pi/2"):
        armctl.ts_model(p, [0.4, 1.6, 2.0, 2.0])


def pd_gravity_text(arm):
    return (f'name = "pd"\n{plant_table(arm)}'
            '[[controller]]\nname = "pd"\ntype = "pd-gravity"\nat = [0.4, -0.3]\n'
            'kp = [60, 20]\nkd = [15, 2]\n'
            '[[simulation]]\nname = "run"\ncontroller = "pd"\nx0 = [1.2, 0.5, 0, 0]\n'
            't_end = 3.0\nrel_tol = 1e-11\nabs_tol = 1e-12\n')


def test_pd_gravity_runs_its_law_and_reports_its_linearisation(other_arm):
    # u = G(q) - Kp (q - q*) - Kd dq, with G of the peer's own constants: the run against
    # solve_ivp, and the reported gain against K - [dG/dq(q*) 0] formed here.
    p = other_arm
    g1 = (p["m1"] * p["lc1"] + p["m2"] * p["l1"]) * p["g"]
    g2 = p["m2"] * p["lc2"] * p["g"]
    kp, kd, target = np.array([60.0, 20.0]), np.array([15.0, 2.0]), np.array([0.4, -0.3])

    def law(x):
        s12 = np.sin(x[0] + x[1])
        gravity = np.array([-g1 * np.sin(x[0]) - g2 * s12, -g2 * s12])
        return gravity - kp * (x[:2] - target) - kd * x[2:]

    s = armctl.load_scenario(pd_gravity_text(p))
    d = armctl.design(s)["controllers"]["pd"]
    assert d["type"] == "pd-gravity" and d["stable"]
    np.testing.assert_array_equal(d["kp"], kp)
    c1, c12 = np.cos(target[0]), np.cos(target.sum())
    dG = np.array([[-g1 * c1 - g2 * c12, -g2 * c12], [-g2 * c12, -g2 * c12]])
    expected = np.hstack([np.diag(kp) - dG, np.diag(kd)])
    np.testing.assert_allclose(d["K"], expected, rtol=1e-12, atol=1e-12)
    r = armctl.simulate(s, "run")["run"]
    assert r["status"] == "ok"
    t, x = r["t"], r["x"]
    ref = scipy.integrate.solve_ivp(lambda _, y: arm_peer.forward_dynamics(p, y, law(y)),
                                    (0, 3.0), x[0], t_eval=t, rtol=1e-10, atol=1e-12,
                                    method="DOP853")
    assert ref.success
    assert np.max(np.abs(ref.y.T - x)) <= 1e-6, np.max(np.abs(ref.y.T - x))
    np.testing.assert_allclose(r["u"], np.array([law(xi) for xi in x]), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(x[-1], np.concatenate([target, [0, 0]]), atol=1e-2)  # 3 s in
