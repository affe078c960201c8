"""The table of docs/numerical-core.md: armctl's and scipy's Riccati solvers on the CAREX/DAREX
cases of scipy's test suite (tests/data/riccati/benchmarks.py), in one run: the largest entry
of each residual (scipy's own measure and bar), armctl's status, and the correct digits of each
solution against a Newton refinement in 60-digit arithmetic (mpmath, when installed; n <= 9).

usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/riccati_table.py"""

import importlib.util
import os
import warnings

import numpy as np
import scipy.linalg

import armctl

SOURCE_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCIPY_DATA = os.path.join(os.path.dirname(scipy.linalg.__file__), "tests", "data")

try:
    import mpmath
except ImportError:  # the digits column needs it
    mpmath = None


def load_cases():
    path = os.path.join(SOURCE_DIR, "tests", "data", "riccati", "benchmarks.py")
    spec = importlib.util.spec_from_file_location("riccati_benchmarks", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return ([("c", c) for c in module.carex() + module.carex_npz(SCIPY_DATA)] +
            [("d", c) for c in module.darex()])


def residual(kind, a, b, q, r, x):
    ah, bh = a.conj().T, b.conj().T
    if kind == "c":
        xb = x @ b
        return np.abs(x @ a + ah @ x + q - xb @ np.linalg.solve(r, xb.conj().T)).max()
    xa, xb = x @ a, x @ b
    return np.abs(ah @ xa - x + q - ah @ xb @ np.linalg.solve(r + bh @ xb, bh @ xa)).max()


def reference(kind, a, b, q, r, x0, steps=8):
    """Newton (Kleinman / Hewer) from x0 in 60 digits, Kronecker-form Lyapunov/Stein solves."""
    mpmath.mp.dps = 60
    A, B, Q, R, X = (mpmath.matrix(m.tolist()) for m in (a, b, q, r, x0))
    n = A.rows
    for _ in range(steps):
        if kind == "c":
            K = mpmath.inverse(R) * (B.T * X)
        else:
            K = mpmath.inverse(R + B.T * X * B) * (B.T * X * A)
        Ac = A - B * K
        rhs = -(Q + K.T * R * K)
        L = mpmath.zeros(n * n, n * n)
        for i in range(n):
            for j in range(n):
                if kind == "d":
                    L[i * n + j, i * n + j] -= 1
                for k in range(n):
                    if kind == "c":
                        L[i * n + j, k * n + j] += Ac[k, i]
                        L[i * n + j, i * n + k] += Ac[k, j]
                    else:
                        for m in range(n):
                            L[i * n + j, k * n + m] += Ac[k, i] * Ac[m, j]
        v = mpmath.lu_solve(L, mpmath.matrix([rhs[i, j] for i in range(n) for j in range(n)]))
        X = mpmath.matrix(n, n)
        for i in range(n):
            for j in range(n):
                X[i, j] = (v[i * n + j] + v[j * n + i]) / 2
    return np.array([[float(X[i, j]) for j in range(n)] for i in range(n)])


def digits(x, ref):
    err = np.linalg.norm(x - ref) / np.linalg.norm(ref)
    return "exact" if err == 0 else f"{-np.log10(err):.1f}"


def main():
    warnings.simplefilter("ignore")
    print("| case | n | scipy's bar | scipy residual | armctl residual | armctl status |"
          " digits scipy / armctl |")
    print("| --- | ---: | ---: | ---: | ---: | --- | --- |")
    for kind, c in load_cases():
        a, b, q, r = (c[k] for k in "ABQR")
        is_complex = any(np.any(m.imag != 0) for m in (a, b, q, r))
        if not is_complex:
            a, b, q, r = a.real, b.real, q.real, r.real
        ours = (armctl.lqr if kind == "c" else armctl.dlqr) if not is_complex else None
        theirs = (scipy.linalg.solve_continuous_are if kind == "c"
                  else scipy.linalg.solve_discrete_are)(a, b, q, r)
        bar = "fails" if c["bar"] is None else f"{c['bar']:.1e}"
        s_res = f"{residual(kind, a, b, q, r, theirs):.1e}"
        if ours is None:
            print(f"| {c['name']} | {a.shape[0]} | {bar} | {s_res} | (C++ ComplexDiscreteLqr: "
                  "tests/control/riccati_benchmarks_test.cpp) | TypeError in Python | |")
            continue
        result = ours(a, b, q, r, allow_indefinite_weights=True)
        a_res = f"{residual(kind, a, b, q, r, result.P):.1e}" if result.ok else "-"
        dig = ""
        if mpmath is not None and a.shape[0] <= 9:
            ref = reference(kind, a, b, q, r, result.P if result.ok else theirs)
            dig = f"{digits(theirs, ref)} / {digits(result.P, ref) if result.ok else '-'}"
        print(f"| {c['name']} | {a.shape[0]} | {bar} | {s_res} | {a_res} | {result.status} |"
              f" {dig} |")


if __name__ == "__main__":
    main()
