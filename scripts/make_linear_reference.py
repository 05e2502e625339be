#!/usr/bin/python3
"""Generates the golden data for tests/linear (see tests/data/linear/README.md).

Run from the repository root with the system Python (which has numpy and scipy):
    /usr/bin/python3 scripts/make_linear_reference.py

Writes
  tests/data/linear/expm_reference.json       scipy.linalg.expm of a few matrices
  tests/data/linear/stiff_chain_response.json exact frequency response of a stiff mass chain
and, with --iibm-dump FILE (a text dump "n m p A B C" of a state-space model),
  tests/data/linear/iibm_axis1_response.json  exact frequency response of that model (u0 -> y0)

The frequency response reference is computed EXACTLY for the floating-point matrices stored in
the file: every double is converted to a Fraction (exact), frequencies are exact rationals, and
(j w I - A) x = B is solved by Gaussian elimination in exact complex-rational arithmetic. The
only rounding is the final conversion of the result to double, so the reference is correct to
about 1e-16 relative, independent of how badly A is scaled.
"""
import json
import platform
import sys
from fractions import Fraction

import numpy as np
import scipy
import scipy.linalg

OUT = "tests/data/linear"


def expm_cases():
    rng = np.random.default_rng(20261213)
    cases = []

    def add(name, M, note):
        M = np.asarray(M, dtype=float)
        cases.append({"name": name, "note": note, "matrix": M.tolist(),
                      "expm": scipy.linalg.expm(M).tolist()})

    base = rng.standard_normal((4, 4))
    n1 = np.abs(base).sum(axis=0).max()
    add("norm_0.01", base * (0.01 / n1), "1-norm 0.01 (below theta_3: degree-3 Pade)")
    add("norm_0.2", base * (0.2 / n1), "1-norm 0.2 (degree-5 Pade)")
    add("norm_0.9", base * (0.9 / n1), "1-norm 0.9 (degree-7 Pade)")
    add("norm_2", base * (2.0 / n1), "1-norm 2 (degree-9 Pade)")
    add("norm_60", rng.standard_normal((5, 5)) * 12.0, "large norm: degree 13 with squarings")
    add("non_normal", [[-1.0, 1e4], [0.0, -2.0]], "strongly non-normal upper triangular")
    S = np.diag([1e-5, 1.0, 1e5, 1e3])
    M = S @ (rng.standard_normal((4, 4)) - 2.0 * np.eye(4)) @ np.linalg.inv(S)
    add("badly_scaled", M, "D M D^-1 with D = diag(1e-5, 1, 1e5, 1e3): entries span 1e-10..1e10")
    A, B, _ = stiff_chain()
    T = 1e-4
    n, m = A.shape[0], B.shape[1]
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = A * T
    aug[:n, n:] = B * T
    add("stiff_chain_zoh_augmented", aug,
        "[A B; 0 0] T for the stiff chain of stiff_chain_response.json, T = 1e-4 s")
    return cases


def stiff_chain():
    """Four masses 1e2, 1, 1e-2, 1e-4 kg joined by springs 1e7, 1e8, 1e10 N/m, the first tied
    to ground by 1e3 N/m; stiffness-proportional damping c = 1e-6 k. Force input on mass 1,
    output the position of mass 4 in micrometres (mixed units, as in real models). States:
    positions (m) then velocities (m/s)."""
    m = np.array([1e2, 1.0, 1e-2, 1e-4])
    k = np.array([1e3, 1e7, 1e8, 1e10])  # k[0] to ground, k[i] between mass i-1 and i
    c = 1e-6 * k
    nm = len(m)
    K = np.zeros((nm, nm))
    Cd = np.zeros((nm, nm))
    K[0, 0] += k[0]
    Cd[0, 0] += c[0]
    for i in range(1, nm):
        for (a, b, val) in ((i - 1, i - 1, 1), (i, i, 1), (i - 1, i, -1), (i, i - 1, -1)):
            K[a, b] += val * k[i]
            Cd[a, b] += val * c[i]
    Minv = np.diag(1.0 / m)
    A = np.block([[np.zeros((nm, nm)), np.eye(nm)], [-Minv @ K, -Minv @ Cd]])
    B = np.zeros((2 * nm, 1))
    B[nm, 0] = 1.0 / m[0]
    C = np.zeros((1, 2 * nm))
    C[0, nm - 1] = 1e6
    return A, B, C


def exact_response(A, B, C, omega):
    """C (j w I - A)^{-1} B in exact rational complex arithmetic (pairs of Fractions)."""
    n = A.shape[0]
    w = Fraction(omega)
    F = [[Fraction(float(A[i, j])) for j in range(n)] for i in range(n)]
    # M = j w I - A as (real, imag) pairs; rhs = B.
    M = [[(-F[i][j], w if i == j else Fraction(0)) for j in range(n)] for i in range(n)]
    r = [(Fraction(float(B[i, 0])), Fraction(0)) for i in range(n)]

    def mul(a, b):
        return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])

    def sub(a, b):
        return (a[0] - b[0], a[1] - b[1])

    def div(a, b):
        d = b[0] * b[0] + b[1] * b[1]
        return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)

    for k in range(n):
        p = next(i for i in range(k, n) if M[i][k] != (0, 0))
        M[k], M[p] = M[p], M[k]
        r[k], r[p] = r[p], r[k]
        for i in range(k + 1, n):
            if M[i][k] == (0, 0):
                continue
            l = div(M[i][k], M[k][k])
            for j in range(k, n):
                M[i][j] = sub(M[i][j], mul(l, M[k][j]))
            r[i] = sub(r[i], mul(l, r[k]))
    x = [None] * n
    for i in reversed(range(n)):
        s = r[i]
        for j in range(i + 1, n):
            s = sub(s, mul(M[i][j], x[j]))
        x[i] = div(s, M[i][i])
    y = (Fraction(0), Fraction(0))
    for j in range(n):
        y = (y[0] + Fraction(float(C[0, j])) * x[j][0], y[1] + Fraction(float(C[0, j])) * x[j][1])
    return float(y[0]), float(y[1])


def read_state_space_dump(path):
    """Reads 'n m p' then A (n x n), B (n x m), C (p x n) as whitespace-separated numbers."""
    tok = open(path).read().split()
    n, m, p = int(tok[0]), int(tok[1]), int(tok[2])
    v = [float(t) for t in tok[3:]]
    A = np.array(v[:n * n]).reshape(n, n)
    v = v[n * n:]
    B = np.array(v[:n * m]).reshape(n, m)
    v = v[n * m:]
    C = np.array(v[:p * n]).reshape(p, n)
    return A, B, C


def main():
    provenance = {
        "tool": "scripts/make_linear_reference.py",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "command": "/usr/bin/python3 scripts/make_linear_reference.py",
    }
    with open(f"{OUT}/expm_reference.json", "w") as f:
        json.dump({"provenance": provenance, "reference": "scipy.linalg.expm",
                   "cases": expm_cases()}, f, indent=1)
    A, B, C = stiff_chain()
    omega = np.logspace(-1, 8, 37)
    resp = [exact_response(A, B, C, w) for w in omega]
    with open(f"{OUT}/stiff_chain_response.json", "w") as f:
        json.dump({"provenance": provenance,
                   "reference": "exact rational Gaussian elimination of (j w I - A) x = B",
                   "A": A.tolist(), "B": B.tolist(), "C": C.tolist(),
                   "omega_rad_s": omega.tolist(),
                   "response_real": [r[0] for r in resp],
                   "response_imag": [r[1] for r in resp]}, f, indent=1)
    if len(sys.argv) > 2 and sys.argv[1] == "--iibm-dump":
        # Optional: exact response of a frozen IIBM 13-state model (input 0 -> output 0); see
        # tests/data/linear/README.md for how the dump is produced.
        A, B, C = read_state_space_dump(sys.argv[2])
        B, C = B[:, :1], C[:1, :]
        omega = np.logspace(-1, 5, 31)
        resp = [exact_response(A, B, C, w) for w in omega]
        with open(f"{OUT}/iibm_axis1_response.json", "w") as f:
            json.dump({"provenance": dict(provenance, command=provenance["command"] +
                                          " --iibm-dump " + sys.argv[2]),
                       "reference": "exact rational Gaussian elimination of (j w I - A) x = B",
                       "A": A.tolist(), "B": B.tolist(), "C": C.tolist(),
                       "omega_rad_s": omega.tolist(),
                       "response_real": [r[0] for r in resp],
                       "response_imag": [r[1] for r in resp]}, f, indent=1)
    print("wrote", OUT, file=sys.stderr)


if __name__ == "__main__":
    main()
