"""The pole-placement requests armctl is tested on, as data.

The requests of SciPy's TestPlacePoles (scipy/signal/tests/test_ltisys.py) and of
python-control's place tests (control/tests/statefbk_test.py, including those it makes of
place_varga), in their order. Each is (name, A, B, poles, placeable): `placeable` is False where
the request is impossible for any eigenvector method (a pole repeated more than rank(B) times),
so that a refusal is the right answer.

Running this file writes benchmarks.json beside it (read by the C++ tests).
"""

import json
import os

import numpy as np


def _request(name, A, B, poles, placeable=True):
    return {"name": name, "A": np.asarray(A, dtype=float), "B": np.asarray(B, dtype=float),
            "poles": np.asarray(poles, dtype=complex), "placeable": placeable}


def requests():
    out = []
    # SciPy test_real: example 1 of Kautsky, Nichols and Van Dooren (1985).
    a = np.array([1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0, 0.6750, 1.067, 4.273,
                  -6.654, 5.893, 0.0480, 4.273, 1.343, -2.104]).reshape(4, 4)
    b = np.array([0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0]).reshape(4, 2)
    out.append(_request("knv-example1", a, b, [-0.2, -0.5, -5.0566, -8.6659]))
    out.append(_request("knv-example1-double", a, b, [2, 2, 3, 3]))
    # SciPy test_complex: Jaulin's linearised car.
    car_a = np.array([[0, 7, 0, 0], [0, 0, 0, 7 / 3.], [0, 0, 0, 0], [0, 0, 0, 0]])
    car_b = np.array([[0, 0], [0, 0], [1, 0], [0, 1]])
    out.append(_request("car", car_a, car_b, [-3, -1, -2 - 1j, -2 + 1j]))
    out.append(_request("car-near-axis", car_a, car_b, [0 - 1e-6j, 0 + 1e-6j, -10, 10]))
    a6 = np.array([-2148, -2902, -2267, -598, -1722, -1829, -165, -283, -2546, -167, -754, -2285,
                   -543, -1700, -584, -2978, -925, -1300, -1583, -984, -386, -2650, -764, -897,
                   -517, -1598, 2, -1709, -291, -338, -153, -1804, -1106, -1168, -867,
                   -2297]).reshape(6, 6)
    b6 = np.array([-108, -374, -524, -1285, -1232, -161, -1204, -672, -637, -15, -483, -23, -931,
                   -780, -1245, -1129, -1290, -1502, -952, -1374, -62, -964, -930, -939, -792,
                   -756, -1437, -491, -1543, -686]).reshape(6, 5)
    out.append(_request("monte-carlo-6", a6, b6,
                        [-25 - 29j, -25 + 29j, 31 - 42j, 31 + 42j, 33 - 41j, 33 + 41j]))
    big_a = np.ones((11, 11)) - np.eye(11)
    big_b = np.ones((11, 10)) - np.diag([1] * 10, 1)[:, 1:]
    big_a[:6, :6] = a6
    big_b[:6, :5] = b6
    out.append(_request("big-11", big_a, big_b,
                        [-10, -20, -30, 40, 50, 60, 70, -20 - 5j, -20 + 5j, 5 + 3j, 5 - 3j]))
    out.append(_request("big-10-real", big_a[:-1, :-1], big_b[:-1, :-1],
                        [-10, -20, -30, -40, -50, -60, -70, -80, -90, -100]))
    out.append(_request("big-10-complex", big_a[:-1, :-1], big_b[:-1, :-1],
                        [-10 + 10j, -20 + 20j, -30 + 30j, -40 + 40j, -50 + 50j, -10 - 10j,
                         -20 - 20j, -30 - 30j, -40 - 40j, -50 - 50j]))
    a5 = np.array([0, 7, 0, 0, 0, 0, 0, 7 / 3., 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 5, 0, 0, 0, 0,
                   9]).reshape(5, 5)
    b5 = np.array([0, 0, 0, 0, 1, 0, 0, 1, 2, 3]).reshape(5, 2)
    out.append(_request("five-one-real", a5, b5, [-2, -3 + 1j, -3 - 1j, -1 + 1j, -1 - 1j]))
    out.append(_request("five-three-real", a5, b5, [-2, -3, -4, -1 + 1j, -1 - 1j]))
    # SciPy test_tricky_B: square B (one solution), then a single column.
    b_square = np.array([0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0, 1, 2, 3, 4, 5, 6, 7,
                         8]).reshape(4, 4)
    out.append(_request("square-b-real", a, b_square, [-0.2, -0.5, -5.0566, -8.6659]))
    out.append(_request("square-b-complex", a, b_square, [-2 + 1j, -2 - 1j, -3, -2]))
    out.append(_request("single-input-complex", a, b_square[:, :1], [-2 + 1j, -2 - 1j, -3, -2]))
    # SciPy test_errors: the request that converges slowly, and the one repeated too often.
    err_a = np.array([0, 7, 0, 0, 0, 0, 0, 7 / 3., 0, 0, 0, 0, 0, 0, 0, 0]).reshape(4, 4)
    err_b = np.array([0, 0, 0, 0, 1, 0, 0, 1]).reshape(4, 2)
    out.append(_request("slow-convergence", err_a, err_b, [-1, -2, -3, -4]))
    out.append(_request("fourfold", err_a, err_b, [-2, -2, -2, -2], placeable=False))
    # python-control testPlace and the place_varga requests.
    pc_a = np.array([[1.380, -0.2077, 6.715, -5.676], [-0.5814, -4.290, 0, 0.6750],
                     [1.067, 4.273, -6.654, 5.893], [0.0480, 4.273, 1.343, -2.104]])
    pc_b = np.array([[0, 5.679], [1.136, 1.136], [0, 0], [-3.146, 0]])
    out.append(_request("control-place", pc_a, pc_b, [-0.5 + 1j, -0.5 - 1j, -5.0566, -8.6659]))
    out.append(_request("control-threefold", pc_a, pc_b, [-0.5, -0.5, -0.5, -8.6659],
                        placeable=False))
    out.append(_request("control-varga-double", [[1., -2.], [3., -4.]], [[5.], [7.]], [-2., -2.],
                        placeable=False))
    out.append(_request("control-bug177", [[0, 1], [100, 0]], [[0], [1]],
                        [-20 + 10j, -20 - 10j]))
    out.append(_request("control-varga-discrete", [[1., 0], [0, 0.5]], [[5.], [7.]], [0.5, 0.5],
                        placeable=False))
    return out


def as_json():
    def encode(m):
        m = np.atleast_2d(np.asarray(m))
        return {"rows": m.shape[0], "cols": m.shape[1], "re": m.real.flatten().tolist()}

    return {"requests": [{"name": r["name"], "A": encode(r["A"]), "B": encode(r["B"]),
                          "poles_re": r["poles"].real.tolist(),
                          "poles_im": r["poles"].imag.tolist(), "placeable": r["placeable"]}
                         for r in requests()]}


if __name__ == "__main__":
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "benchmarks.json"),
              "w") as f:
        json.dump(as_json(), f, separators=(",", ":"))
        f.write("\n")
