"""The linear design functions against scipy: Riccati solutions, placement, discretisation."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import armctl


def random_system(rng, n, m):
    """A random (A, B, Q, R) with (A, B) controllable and Q > 0 (so a stabilising P exists)."""
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    M = rng.standard_normal((n, n))
    Q = M @ M.T + 0.1 * np.eye(n)
    N = rng.standard_normal((m, m))
    R = N @ N.T + np.eye(m)
    return A, B, Q, R


def rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


@pytest.mark.parametrize("seed", range(30))
def test_lqr_matches_scipy_care(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 11)), int(rng.integers(1, 4))
    A, B, Q, R = random_system(rng, n, m)
    r = armctl.lqr(A, B, Q, R)
    assert r.ok and r.status == "success", r.message
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ P)
    assert r.K.shape == (m, n) and r.P.shape == (n, n)
    assert rel(r.P, P) <= 1e-10, (n, m, rel(r.P, P))
    assert rel(r.K, K) <= 1e-10, (n, m, rel(r.K, K))
    assert np.all(np.linalg.eigvals(A - B @ r.K).real < 0)
    np.testing.assert_allclose(np.sort_complex(r.poles), np.sort_complex(np.linalg.eigvals(A - B @ r.K)),
                               rtol=1e-8, atol=1e-10)


def test_lqr_cross_weight_matches_scipy():
    rng = np.random.default_rng(7)
    A, B, Q, R = random_system(rng, 4, 2)
    N = 0.1 * rng.standard_normal((4, 2))
    r = armctl.lqr(A, B, Q, R, N=N)
    P = scipy.linalg.solve_continuous_are(A, B, Q, R, s=N)
    assert rel(r.P, P) <= 1e-10
    assert rel(r.K, np.linalg.solve(R, B.T @ P + N.T)) <= 1e-10


@pytest.mark.parametrize("seed", range(10))
def test_dlqr_matches_scipy_dare(seed):
    rng = np.random.default_rng(100 + seed)
    n, m = int(rng.integers(1, 9)), int(rng.integers(1, 4))
    A, B, Q, R = random_system(rng, n, m)
    A = A / (1.0 + np.max(np.abs(np.linalg.eigvals(A))))  # moderate, some modes unstable after B
    r = armctl.dlqr(A, B, Q, R)
    assert r.ok, r.message
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    assert rel(r.P, P) <= 1e-10
    assert rel(r.K, np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)) <= 1e-10


def test_lqr_refusal_is_a_status_not_an_exception():
    A = np.diag([1.0, -1.0])
    B = np.array([[0.0], [1.0]])  # the unstable mode is not controllable
    r = armctl.lqr(A, B, np.eye(2), np.eye(1))
    assert not r.ok and r.status == "not stabilisable", (r.status, r.message)


@pytest.mark.parametrize("seed", range(10))
def test_place_puts_the_poles_where_asked(seed):
    rng = np.random.default_rng(200 + seed)
    n, m = int(rng.integers(2, 9)), int(rng.integers(1, 4))
    A, B, _, _ = random_system(rng, n, m)
    poles = -np.linspace(1.0, 3.0, n)
    if n >= 4:
        poles = np.concatenate([[-1 + 2j, -1 - 2j], poles[2:]])
    K = armctl.place(A, B, poles)
    assert K.shape == (m, n)
    achieved = np.sort_complex(np.linalg.eigvals(A - B @ K))
    np.testing.assert_allclose(achieved, np.sort_complex(poles), rtol=1e-7, atol=1e-8)


def test_place_refuses_a_pole_more_often_than_rank_b():
    # An impossible request, not a numerical failure: ValueError with the reason.
    A = np.array([[0.0, 1.0], [2.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    with pytest.raises(ValueError, match="repeated 2 times, more than rank"):
        armctl.place(A, B, [-1.0, -1.0])


def test_place_with_a_wrong_pole_count_is_a_value_error():
    A = np.array([[0.0, 1.0], [2.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    for poles in ([-1.0], [-1.0, -2.0, -3.0]):
        with pytest.raises(ValueError, match="place: poles: .* for a system of 2 states"):
            armctl.place(A, B, poles)


def test_c2d_refuses_an_exponential_that_overflows():
    # exp(A T) beyond double precision: NaN matrices were returned as a result.
    A = np.array([[800.0, 0.0], [0.0, -1.0]])
    B = np.array([[1.0], [0.0]])
    with pytest.raises(ValueError, match="overflows"):
        armctl.c2d(A, B, 1.0)
    Ad, _ = armctl.c2d(A, B, 0.5)  # exp(400) is finite
    assert np.isfinite(Ad).all()


@pytest.mark.parametrize("T", [1e-3, 0.05, 0.5])
def test_c2d_matches_scipy_zoh(T):
    rng = np.random.default_rng(3)
    A, B, _, _ = random_system(rng, 5, 2)
    Ad, Bd = armctl.c2d(A, B, T)
    Ad_s, Bd_s, *_ = scipy.signal.cont2discrete((A, B, np.eye(5), np.zeros((5, 2))), T, "zoh")
    assert rel(Ad, Ad_s) <= 1e-12 and rel(Bd, Bd_s) <= 1e-11


def test_ctrb_and_obsv_are_the_kalman_matrices():
    rng = np.random.default_rng(4)
    A, B, _, _ = random_system(rng, 4, 2)
    C = rng.standard_normal((3, 4))
    Cm = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(4)])
    Om = np.vstack([C @ np.linalg.matrix_power(A, k) for k in range(4)])
    np.testing.assert_allclose(armctl.ctrb(A, B), Cm, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(armctl.obsv(A, C), Om, rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("call", [
    lambda: armctl.lqr(np.eye(3), np.ones((2, 1)), np.eye(3), np.eye(1)),
    lambda: armctl.lqr(np.eye(2), np.ones((2, 1)), np.eye(3), np.eye(1)),
    lambda: armctl.lqr(np.eye(2) * np.nan, np.ones((2, 1)), np.eye(2), np.eye(1)),
    lambda: armctl.c2d(np.eye(2), np.ones((2, 1)), -1.0),
    lambda: armctl.place(np.eye(2), np.ones((3, 1)), [-1.0, -2.0]),
])
def test_bad_shapes_and_values_raise_valueerror(call):
    with pytest.raises(ValueError):
        call()
