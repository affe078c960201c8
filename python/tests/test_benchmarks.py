"""armctl's Riccati solvers and placement against scipy on the benchmark collections, in the same
run: the CAREX/DAREX cases of scipy's own test suite (tests/data/riccati/benchmarks.py, and the
five CAREX cases scipy ships as .npz files), and the placement requests of scipy's and
python-control's tests (tests/data/placement/benchmarks.py). A success must meet scipy's own
accuracy bar; the ones scipy marks as failing are reported by what armctl does on them."""

import importlib.util
import json
import os

import numpy as np
import pytest
import scipy
import scipy.linalg
import scipy.optimize
import scipy.signal

import armctl

SOURCE_DIR = os.environ.get(
    "ARMCTL_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))


def load_data_module(folder):
    """tests/data/<folder>/benchmarks.py as a module of its own name."""
    path = os.path.join(SOURCE_DIR, "tests", "data", folder, "benchmarks.py")
    spec = importlib.util.spec_from_file_location(f"{folder}_benchmarks", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


riccati = load_data_module("riccati")
placement = load_data_module("placement")
SCIPY_DATA = os.path.join(os.path.dirname(scipy.linalg.__file__), "tests", "data")


def test_the_json_the_cpp_tests_read_is_what_the_python_files_describe():
    for module, folder in ((riccati, "riccati"), (placement, "placement")):
        with open(os.path.join(SOURCE_DIR, "tests", "data", folder, "benchmarks.json")) as f:
            assert json.load(f) == json.loads(json.dumps(module.as_json()))


def real_cases():
    cases = [("c", c) for c in riccati.carex() + riccati.carex_npz(SCIPY_DATA)]
    cases += [("d", c) for c in riccati.darex()]
    out = []
    for kind, c in cases:
        if all(np.all(c[k].imag == 0) for k in "ABQR"):
            out.append((kind, {**c, **{k: c[k].real for k in "ABQR"}}))
    return out


def residual(kind, a, b, q, r, x):
    if kind == "c":
        xb = x @ b
        return np.abs(x @ a + a.T @ x + q - xb @ np.linalg.solve(r, xb.T)).max()
    xa, xb = x @ a, x @ b
    return np.abs(a.T @ xa - x + q - a.T @ xb @ np.linalg.solve(r + b.T @ xb, xb.T @ a)).max()


def relative_residual(kind, a, b, q, r, x):
    """||Riccati(x)||_F over the sum of its terms' norms (lqr.hpp's measure)."""
    if kind == "c":
        atx = a.T @ x
        quad = (x @ b) @ np.linalg.solve(r, b.T @ x)
        res = atx + atx.T - quad + q
        scale = 2 * np.linalg.norm(atx) + np.linalg.norm(quad) + np.linalg.norm(q)
    else:
        atxa = a.T @ x @ a
        quad = (a.T @ x @ b) @ np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
        res = atxa - x - quad + q
        scale = (np.linalg.norm(atxa) + np.linalg.norm(x) + np.linalg.norm(quad)
                 + np.linalg.norm(q))
    return np.linalg.norm(res) / scale


@pytest.mark.parametrize("kind, case", real_cases(),
                         ids=lambda v: v["name"] if isinstance(v, dict) else v)
def test_a_riccati_success_meets_scipys_bar(kind, case):
    a, b, q, r = (case[k] for k in "ABQR")
    solve = armctl.lqr if kind == "c" else armctl.dlqr
    result = solve(a, b, q, r, allow_indefinite_weights=True)
    if case["name"] in ("carex11", "carex14"):
        assert result.status == "marginally stable", result.message
        return
    if case["name"] == "carex20":  # n = 421; scipy's residual there is 1e5
        assert result.status in ("success", "inaccurate solution"), result.message
        if not result.ok:
            return
    assert result.ok, (case["name"], result.status, result.message)
    # The relative residual, recomputed here, is under armctl's bar on every success (scipy's
    # test has no bar on carex7, 12, 17, 19).
    assert relative_residual(kind, a, b, q, r, result.P) <= 1e-10, case["name"]
    ours = residual(kind, a, b, q, r, result.P)
    if case["bar"] is not None:
        assert ours <= case["bar"], (case["name"], ours, case["bar"])
        theirs = (scipy.linalg.solve_continuous_are if kind == "c"
                  else scipy.linalg.solve_discrete_are)(a, b, q, r)
        assert residual(kind, a, b, q, r, theirs) <= case["bar"]
    assert np.all(np.real(result.poles) < 0) if kind == "c" else np.all(np.abs(result.poles) < 1)


@pytest.mark.parametrize("function", [armctl.lqr, armctl.dlqr])
@pytest.mark.parametrize("argument", ["A", "B", "Q", "R", "N"])
@pytest.mark.parametrize("bad", [1j, None, "x"])
def test_complex_object_and_text_arrays_are_a_type_error_naming_the_argument(function, argument,
                                                                            bad):
    args = {"A": np.eye(2), "B": np.ones((2, 1)), "Q": np.eye(2), "R": np.eye(1),
            "N": np.zeros((2, 1))}
    if bad == 1j:
        args[argument] = args[argument] * (1 + 1j)
    else:
        args[argument] = np.array(args[argument], dtype=object)
        args[argument].flat[0] = bad
    with pytest.raises(TypeError, match=f": {argument}: expected a real matrix"):
        function(**args)


@pytest.mark.parametrize("call, name", [
    (lambda z: armctl.place(np.eye(2), np.ones((2, 1)) * z, [-1, -2]), "place: B"),
    (lambda z: armctl.ctrb(np.eye(2) * z, np.ones((2, 1))), "ctrb: A"),
    (lambda z: armctl.obsv(np.eye(2), np.ones((1, 2)) * z), "obsv: C"),
    (lambda z: armctl.c2d(np.eye(2) * z, np.ones((2, 1)), 0.1), "c2d: A"),
])
def test_the_other_control_functions_refuse_complex_matrices(call, name):
    with pytest.raises(TypeError, match=f"{name}: expected a real matrix"):
        call(1 + 1j)


def test_place_takes_complex_poles_but_not_a_complex_system():
    A = np.array([[0.0, 1.0], [-2.0, -1.0]])
    B = np.array([[0.0], [1.0]])
    K = armctl.place(A, B, [-1 + 2j, -1 - 2j])
    assert np.allclose(np.sort_complex(np.linalg.eigvals(A - B @ K)), [-1 - 2j, -1 + 2j])
    with pytest.raises(TypeError, match="place: A: expected a real matrix"):
        armctl.place(A * 1j, B, [-1, -2])
    with pytest.raises(TypeError, match="place: poles: expected real or complex numbers"):
        armctl.place(A, B, ["a", "b"])


def eigenvector_condition(A, B, K):
    _, V = np.linalg.eig(A - B @ K)
    return np.linalg.cond(V / np.linalg.norm(V, axis=0))


def matched_error(A, B, K, poles):
    achieved = np.linalg.eigvals(A - B @ K)
    cost = np.abs(poles[:, None] - achieved[None, :]) / np.maximum(1, np.abs(poles))[:, None]
    rows, cols = scipy.optimize.linear_sum_assignment(cost)
    return cost[rows, cols].max()


@pytest.mark.parametrize("request_", placement.requests(), ids=lambda r: r["name"])
def test_placement_places_what_scipys_yt_places(request_):
    A, B, poles = request_["A"], request_["B"], request_["poles"]
    if not request_["placeable"]:
        with pytest.raises(ValueError, match="more than rank"):
            armctl.place(A, B, poles)
        with pytest.raises(ValueError):
            scipy.signal.place_poles(A, B, poles)
        return
    K = armctl.place(A, B, poles)
    assert np.isfinite(K).all()
    assert matched_error(A, B, K, poles) <= 1e-8
    # The same gain, to the bit, for the poles reversed.
    assert np.array_equal(armctl.place(A, B, poles[::-1]), K)
    yt = scipy.signal.place_poles(A, B, poles, method="YT", maxiter=1000)
    # As robust as YT's to a small factor (KNV's method 0 and YT optimise different measures).
    assert eigenvector_condition(A, B, K) <= 4 * eigenvector_condition(A, B, yt.gain_matrix)


@pytest.mark.parametrize("call, name", [
    (lambda z: armctl.forward_dynamics(armctl.ArmParameters(), np.zeros(4) * z, np.zeros(2)),
     "x"),
    (lambda z: armctl.forward_dynamics(armctl.ArmParameters(), np.zeros(4), np.zeros(2) * z),
     "u"),
    (lambda z: armctl.mass_matrix(armctl.ArmParameters(), np.zeros(2) * z), "q"),
    (lambda z: armctl.linearize(armctl.ArmParameters(), np.zeros(2) * z), "q0"),
    (lambda z: armctl.ts_model(armctl.ArmParameters(), np.full(4, 0.5) * z), "box"),
])
def test_the_model_functions_refuse_complex_states(call, name):
    # numpy's float64 cast would drop the imaginary part with only a ComplexWarning.
    with pytest.raises(TypeError, match=f"^{name}: expected real numbers"):
        call(1 + 1j)
    call(1.0)  # the same call with real data works
