"""The Riccati benchmark cases armctl is tested on, as data.

CAREX: P. Benner, A. J. Laub, V. Mehrmann, "A collection of benchmark examples for the numerical
solution of algebraic Riccati equations I: continuous-time case", TU Chemnitz SPC 95_22, 1995.
DAREX: the discrete-time companion, SPC 95_23 (Abels & Benner's DAREX for the SLICOT versions).
Both with their default parameters, in the order and selection of SciPy's own test suite
(scipy/linalg/tests/test_solvers.py), together with SciPy's accuracy bar for each case: the
largest absolute entry of the residual that SciPy's test accepts (None where SciPy's test marks
the case as a known failure). The five CAREX cases that SciPy reads from .npz files (6, 15, 18,
19, 20) are not written out here: tests load them from the installed SciPy package.

Running this file writes benchmarks.json beside it (read by the C++ tests); the Python tests check
that the JSON is what this file describes.
"""

import json
import os

import numpy as np


def _bar(decimals):
    # numpy's assert_array_almost_equal(decimal=d): |x - y| < 1.5 * 10**-d.
    return None if decimals is None else 1.5 * 10.0 ** (-decimals)


def _block_diag(*blocks):
    blocks = [np.atleast_2d(np.asarray(b, dtype=complex)) for b in blocks]
    n = sum(b.shape[0] for b in blocks)
    m = sum(b.shape[1] for b in blocks)
    out = np.zeros((n, m), dtype=complex)
    i = j = 0
    for b in blocks:
        out[i:i + b.shape[0], j:j + b.shape[1]] = b
        i += b.shape[0]
        j += b.shape[1]
    return out


def _case(name, a, b, q, r, bar, note=None):
    return {"name": name, "A": np.atleast_2d(np.asarray(a, dtype=complex)),
            "B": np.atleast_2d(np.asarray(b, dtype=complex)),
            "Q": np.atleast_2d(np.asarray(q, dtype=complex)),
            "R": np.atleast_2d(np.asarray(r, dtype=complex)), "bar": bar, "note": note}


def carex():
    """The continuous-time cases written out (name carex<k>), without the .npz ones."""
    c = []
    c.append(_case("carex1", np.diag([1.0], 1), [[0], [1]], _block_diag(1.0, 2.0), 1, _bar(14)))
    c.append(_case("carex2", [[4, 3], [-4.5, -3.5]], [[1], [-1]], [[9, 6], [6, 4.0]], 1,
                   _bar(12)))
    c.append(_case("carex3",
                   [[0, 1, 0, 0], [0, -1.89, 0.39, -5.53], [0, -0.034, -2.98, 2.43],
                    [0.034, -0.0011, -0.99, -0.21]],
                   [[0, 0], [0.36, -1.6], [-0.95, -0.032], [0.03, 0]],
                   [[2.313, 2.727, 0.688, 0.023], [2.727, 4.271, 1.148, 0.323],
                    [0.688, 1.148, 0.313, 0.102], [0.023, 0.323, 0.102, 0.083]],
                   np.eye(2), _bar(13)))
    c.append(_case("carex4",
                   [[-0.991, 0.529, 0, 0, 0, 0, 0, 0],
                    [0.522, -1.051, 0.596, 0, 0, 0, 0, 0],
                    [0, 0.522, -1.118, 0.596, 0, 0, 0, 0],
                    [0, 0, 0.522, -1.548, 0.718, 0, 0, 0],
                    [0, 0, 0, 0.922, -1.64, 0.799, 0, 0],
                    [0, 0, 0, 0, 0.922, -1.721, 0.901, 0],
                    [0, 0, 0, 0, 0, 0.922, -1.823, 1.021],
                    [0, 0, 0, 0, 0, 0, 0.922, -1.943]],
                   np.array([[3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
                             [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96]]).T
                   * 0.001,
                   [[1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1],
                    [0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
                    [0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
                    [0.5, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.5, 0.0, 0.0, 0.1, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
                    [0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1]],
                   np.eye(2), _bar(14)))
    c.append(_case("carex5",
                   [[-4.019, 5.120, 0., 0., -2.082, 0., 0., 0., 0.870],
                    [-0.346, 0.986, 0., 0., -2.340, 0., 0., 0., 0.970],
                    [-7.909, 15.407, -4.069, 0., -6.450, 0., 0., 0., 2.680],
                    [-21.816, 35.606, -0.339, -3.870, -17.800, 0., 0., 0., 7.390],
                    [-60.196, 98.188, -7.907, 0.340, -53.008, 0., 0., 0., 20.400],
                    [0, 0, 0, 0, 94.000, -147.200, 0., 53.200, 0.],
                    [0, 0, 0, 0, 0, 94.000, -147.200, 0, 0],
                    [0, 0, 0, 0, 0, 12.800, 0.000, -31.600, 0],
                    [0, 0, 0, 0, 12.800, 0.000, 0.000, 18.800, -31.600]],
                   [[0.010, -0.011, -0.151], [0.003, -0.021, 0.000], [0.009, -0.059, 0.000],
                    [0.024, -0.162, 0.000], [0.068, -0.445, 0.000], [0, 0, 0], [0, 0, 0],
                    [0, 0, 0], [0, 0, 0]],
                   np.eye(9), np.eye(3), _bar(11)))
    c.append(_case("carex7", [[1, 0], [0, -2.0]], [[1e-6], [0]], np.ones((2, 2)), 1.0, None,
                   "SciPy: bad residual accuracy"))
    c.append(_case("carex8", _block_diag(-0.1, -0.02), [[0.100, 0.000], [0.001, 0.010]],
                   [[100, 1000], [1000, 10000]], np.ones((2, 2)) + _block_diag(1e-6, 0),
                   _bar(5)))
    c.append(_case("carex9", [[0, 1e6], [0, 0]], [[0], [1.0]], np.eye(2), 1.0, _bar(7)))
    c.append(_case("carex10", [[1.0000001, 1], [1.0, 1.0000001]], np.eye(2), np.eye(2),
                   np.eye(2), _bar(14)))
    c.append(_case("carex11", [[3, 1.0], [4, 2]], [[1], [1]], [[-11, -5], [-5, -2.0]], 1.0,
                   _bar(14)))
    t = np.array([[1.0, -2.0, -2.0], [-2.0, 1.0, -2.0], [-2.0, -2.0, 1.0]])
    c.append(_case("carex12",
                   np.array([[7e6, 2e6, 0.0], [2e6, 6e6, -2e6], [0.0, -2e6, 5e6]]) / 3,
                   np.eye(3), t @ np.diag([1e-6, 1, 1e6]) @ t / 9, np.eye(3) * 1e6, None,
                   "SciPy: bad residual accuracy"))
    c.append(_case("carex13",
                   [[0, 0.4, 0, 0], [0, 0, 0.345, 0], [0, -0.524e6, -0.465e6, 0.262e6],
                    [0, 0, 0, -1e6]],
                   [[0], [0], [0], [1e6]], np.diag([1, 0, 1, 0]), 1.0, _bar(9)))
    c.append(_case("carex14",
                   [[-1e-6, 1, 0, 0], [-1, -1e-6, 0, 0], [0, 0, 1e-6, 1], [0, 0, -1, 1e-6]],
                   np.ones((4, 1)), np.ones((4, 4)), 1.0, _bar(14)))
    a16 = np.eye(64, 64, k=-1) + np.eye(64, 64) * (-2.0) + np.eye(64, 64, k=1)
    a16[0, 63] = a16[63, 0] = 1.0
    c.append(_case("carex16", a16, np.eye(64), np.eye(64), np.eye(64), _bar(14)))
    c.append(_case("carex17", np.diag(np.ones(20), 1), np.flipud(np.eye(21, 1)),
                   np.eye(21, 1) @ np.eye(21, 1).T, 1, None, "SciPy: bad residual accuracy"))
    return c


def carex_npz(folder):
    """The cases SciPy stores as .npz in `folder` (its linalg/tests/data), with their bars."""
    bars = {6: (_bar(6), None), 15: (_bar(13), None), 18: (_bar(12), None),
            19: (None, "SciPy: bad residual accuracy"), 20: (None, "SciPy: bad residual accuracy")}
    out = []
    for k, (bar, note) in bars.items():
        with np.load(os.path.join(folder, "carex_%d_data.npz" % k)) as d:
            out.append(_case("carex%d" % k, d["A"], d["B"], d["Q"], d["R"], bar, note))
    return out


def darex():
    """The discrete-time cases: SciPy's three complex ones and its user report, then DAREX."""
    c = []
    c.append(_case("complex-a", [[2, 1 - 2j], [0, -3j]], [[0], [1]], [[1, 0], [0, 2]], [[1]],
                   1.5e-12))
    c.append(_case("complex-b", [[2, 1], [0, -1]], [[-2j], [1j]], [[1, 0], [0, 2]], [[1]],
                   1.5e-14))
    c.append(_case("complex-qr", [[3, 1], [0, -1]], [[1, 2], [1, 3]], [[1, 1 + 1j], [1 - 1j, 2]],
                   [[2, -2j], [2j, 3]], 1.5e-13))
    c.append(_case("gh2251",
                   [[0.63399379, 0.54906824, 0.76253406], [0.5404729, 0.53745766, 0.08731853],
                    [0.27524045, 0.84922129, 0.4681622]],
                   [[0.96861695], [0.05532739], [0.78934047]], np.eye(3), np.eye(1), 1.5e-14))
    c.append(_case("darex1", [[4, 3], [-4.5, -3.5]], [[1], [-1]], [[9, 6], [6, 4]], [[1]],
                   1.5e-13))
    c.append(_case("darex2", [[0.9512, 0], [0, 0.9048]], [[4.877, 4.877], [-1.1895, 3.569]],
                   [[0.005, 0], [0, 0.02]], [[1 / 3, 0], [0, 3]], 1.5e-16))
    c.append(_case("darex3", [[2, -1], [1, 0]], [[1], [0]], [[0, 0], [0, 1]], [[0]], 1.5e-18,
                   "R = 0"))
    c.append(_case("darex4", [[0, 1], [0, -1]], [[1, 0], [2, 1]],
                   np.array([[-4, -4], [-4, 7]]) * (1 / 11), [[9, 3], [3, 1]], 1.5e-14,
                   "R singular; the collection's cross term S is left out, as in SciPy"))
    c.append(_case("darex5", [[0, 1], [0, 0]], [[0], [1]], [[1, 2], [2, 4]], [[1]], 1.5e-14))
    c.append(_case("darex6",
                   [[0.998, 0.067, 0, 0], [-.067, 0.998, 0, 0], [0, 0, 0.998, 0.153],
                    [0, 0, -.153, 0.998]],
                   [[0.0033, 0.0200], [0.1000, -.0007], [0.0400, 0.0073], [-.0028, 0.1000]],
                   [[1.87, 0, 0, -0.244], [0, 0.744, 0.205, 0], [0, 0.205, 0.589, 0],
                    [-0.244, 0, 0, 1.048]],
                   np.eye(2), 1.5e-13))
    c.append(_case("darex7",
                   [[0.984750, -.079903, 0.0009054, -.0010765],
                    [0.041588, 0.998990, -.0358550, 0.0126840],
                    [-.546620, 0.044916, -.3299100, 0.1931800],
                    [2.662400, -.100450, -.9245500, -.2632500]],
                   [[0.0037112, 0.0007361], [-.0870510, 9.3411e-6], [-1.198440, -4.1378e-4],
                    [-3.192700, 9.2535e-4]],
                   np.eye(4) * 1e-2, np.eye(2), 1.5e-14))
    c.append(_case("darex8",
                   [[-0.6000000, -2.2000000, -3.6000000, -5.4000180],
                    [1.0000000, 0.6000000, 0.8000000, 3.3999820],
                    [0.0000000, 1.0000000, 1.8000000, 3.7999820],
                    [0.0000000, 0.0000000, 0.0000000, -0.9999820]],
                   [[1.0, -1.0, -1.0, -1.0], [0.0, 1.0, -1.0, -1.0], [0.0, 0.0, 1.0, -1.0],
                    [0.0, 0.0, 0.0, 1.0]],
                   [[2, 1, 3, 6], [1, 2, 2, 5], [3, 2, 6, 11], [6, 5, 11, 22]], np.eye(4),
                   2.5e-13))
    c.append(_case("darex9",
                   np.array([[95.4070, 1.9643, 0.3597, 0.0673, 0.0190],
                             [40.8490, 41.3170, 16.0840, 4.4679, 1.1971],
                             [12.2170, 26.3260, 36.1490, 15.9300, 12.3830],
                             [4.1118, 12.8580, 27.2090, 21.4420, 40.9760],
                             [0.1305, 0.5808, 1.8750, 3.6162, 94.2800]]) * 0.01,
                   np.array([[0.0434, -0.0122], [2.6606, -1.0453], [3.7530, -5.5100],
                             [3.6076, -6.6000], [0.4617, -0.9148]]) * 0.01,
                   np.eye(5), np.eye(2), 1.5e-13))
    q10 = np.zeros((6, 6))
    q10[0:2, 0:2] = [[1, 1], [1, 1]]
    q10[3:5, 3:5] = [[1, -1], [-1, 1]]
    c.append(_case("darex10", np.kron(np.eye(2), np.diag([1, 1], k=1)),
                   np.kron(np.eye(2), np.array([[0], [0], [1]])), q10, [[3, 0], [0, 1]],
                   1.5e-14))
    c.append(_case("darex11",
                   0.001 * np.array(
                       [[870.1, 135.0, 11.59, .5014, -37.22, .3484, 0, 4.242, 7.249],
                        [76.55, 897.4, 12.72, 0.5504, -40.16, .3743, 0, 4.53, 7.499],
                        [-127.2, 357.5, 817, 1.455, -102.8, .987, 0, 11.85, 18.72],
                        [-363.5, 633.9, 74.91, 796.6, -273.5, 2.653, 0, 31.72, 48.82],
                        [-960, 1645.9, -128.9, -5.597, 71.42, 7.108, 0, 84.52, 125.9],
                        [-664.4, 112.96, -88.89, -3.854, 84.47, 13.6, 0, 144.3, 101.6],
                        [-410.2, 693, -54.71, -2.371, 66.49, 12.49, .1063, 99.97, 69.67],
                        [-179.9, 301.7, -23.93, -1.035, 60.59, 22.16, 0, 213.9, 35.54],
                        [-345.1, 580.4, -45.96, -1.989, 105.6, 19.86, 0, 219.1, 215.2]]),
                   np.array([[4.7600, -0.5701, -83.6800], [0.8790, -4.7730, -2.7300],
                             [1.4820, -13.1200, 8.8760], [3.8920, -35.1300, 24.8000],
                             [10.3400, -92.7500, 66.8000], [7.2030, -61.5900, 38.3400],
                             [4.4540, -36.8300, 20.2900], [1.9710, -15.5400, 6.9370],
                             [3.7730, -30.2800, 14.6900]]) * 0.001,
                   np.diag([50, 0, 0, 0, 50, 0, 0, 0, 0]), np.eye(3), 1.5e-12))
    c.append(_case("darex12", [[0, 1e6], [0, 0]], [[0], [1]], np.eye(2), [[1]], 2.0e-2,
                   "the collection's numerically least accurate example"))
    c.append(_case("darex13", np.array([[16, 10, -2], [10, 13, -8], [-2, -8, 7]]) * (1 / 9),
                   np.eye(3), 1e6 * np.eye(3), 1e6 * np.eye(3), 2.0e-4))
    c.append(_case("darex14",
                   [[1 - 1 / 1e8, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]],
                   [[1e-08], [0], [0], [0]], np.diag([0, 0, 0, 1]), [[0.25]], 1.5e-6))
    c.append(_case("darex15", np.eye(100, k=1), np.flipud(np.eye(100, 1)), np.eye(100), [[1]],
                   1.5e-10))
    return c


def _encode(m):
    m = np.asarray(m)
    out = {"rows": m.shape[0], "cols": m.shape[1], "re": m.real.flatten().tolist()}
    if np.any(m.imag != 0):
        out["im"] = m.imag.flatten().tolist()
    return out


def as_json():
    def encode(case):
        out = {k: _encode(case[k]) for k in ("A", "B", "Q", "R")}
        out.update(name=case["name"], bar=case["bar"], note=case["note"])
        return out
    return {"carex": [encode(c) for c in carex()], "darex": [encode(c) for c in darex()]}


if __name__ == "__main__":
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "benchmarks.json"),
              "w") as f:
        json.dump(as_json(), f, indent=None, separators=(",", ":"))
        f.write("\n")
