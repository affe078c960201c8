"""The arm's dynamics against an independent numpy model (bench/python/arm_peer.py)."""

import numpy as np
import pytest

import armctl
import arm_peer


def test_forward_dynamics_matches_the_numpy_model(other_arm):
    p = armctl.ArmParameters(**other_arm)
    rng = np.random.default_rng(1)
    x = rng.uniform(-2, 2, (200, 4))
    u = rng.uniform(-20, 20, (200, 2))
    batch = armctl.forward_dynamics(p, x, u)
    assert batch.shape == (200, 4)
    for i in range(200):
        ref = np.array(arm_peer.forward_dynamics(other_arm, x[i], u[i]))
        np.testing.assert_allclose(batch[i], ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(armctl.forward_dynamics(p, x[i], u[i]), batch[i])
    # One input for every state.
    shared = armctl.forward_dynamics(p, x, u[0])
    np.testing.assert_array_equal(shared[5], armctl.forward_dynamics(p, x[5], u[0]))


def test_mass_matrix_is_symmetric_positive_and_gives_the_accelerations(other_arm):
    p = armctl.ArmParameters(**other_arm)
    q = np.array([0.3, -1.1])
    M = armctl.mass_matrix(p, q)
    assert M.shape == (2, 2)
    np.testing.assert_allclose(M, M.T, rtol=0, atol=0)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # M qdd = u - h(q, 0): with the arm at rest, the torque change du gives qdd change M^-1 du.
    x = np.array([0.3, -1.1, 0.0, 0.0])
    du = np.array([1.0, -2.0])
    dqdd = armctl.forward_dynamics(p, x, du)[2:] - armctl.forward_dynamics(p, x, np.zeros(2))[2:]
    np.testing.assert_allclose(M @ dqdd, du, rtol=1e-12, atol=1e-12)


def test_a_non_finite_configuration_is_a_value_error(other_arm):
    p = armctl.ArmParameters(**other_arm)
    for q in ([np.nan, 0.0], [0.0, np.inf]):
        with pytest.raises(ValueError, match="q0: every entry must be finite"):
            armctl.linearize(p, q)
        with pytest.raises(ValueError, match="q: every entry must be finite"):
            armctl.mass_matrix(p, q)


def test_linearize_is_the_jacobian(other_arm):
    p = armctl.ArmParameters(**other_arm)
    A, B = armctl.linearize(p)
    assert A.shape == (4, 4) and B.shape == (4, 2)
    h = 1e-6
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        col = (np.array(arm_peer.forward_dynamics(other_arm, e, [0, 0]))
               - np.array(arm_peer.forward_dynamics(other_arm, -e, [0, 0]))) / (2 * h)
        np.testing.assert_allclose(A[:, j], col, rtol=1e-6, atol=1e-6)


def test_thesis_linearisation_is_the_printed_one():
    A, B = armctl.linearize(armctl.ArmParameters())
    np.testing.assert_allclose(A[2], [16.9502, -0.6888, -2.2928, 4.1778], atol=5e-5)
    np.testing.assert_allclose(B[3], [-0.8356, 11.3322], atol=5e-5)


def test_bad_parameters_name_the_field():
    with pytest.raises(ValueError, match=r"plant\.m1: must be > 0 \(got -1\)"):
        armctl.ArmParameters(m1=-1)
    p = armctl.ArmParameters()
    with pytest.raises(ValueError, match=r"plant\.d2"):
        p.d2 = -0.5
    assert p.d2 == 5.0
    with pytest.raises(TypeError):
        armctl.ArmParameters(1.0)  # keyword arguments only


@pytest.mark.parametrize("x, u, field", [
    (np.zeros(3), np.zeros(2), "x"),
    (np.zeros((5, 3)), np.zeros(2), "x"),
    (np.zeros(4), np.zeros(3), "u"),
    (np.zeros((5, 4)), np.zeros((4, 2)), "u"),
    (np.zeros((2, 2, 4)), np.zeros(2), "x"),
])
def test_wrong_shapes_are_refused(x, u, field):
    with pytest.raises(ValueError, match=f"^{field}: expected shape"):
        armctl.forward_dynamics(armctl.ArmParameters(), x, u)
