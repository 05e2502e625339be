#!/usr/bin/python3
"""Reference solutions of the continuous algebraic Riccati equation for tests/control/riccati_test.cc.

    A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0

Independent tool: scipy.linalg.solve_continuous_are(A, B, Q, R, e=None, s=N) (LAPACK-based
Schur/QZ method on the extended pencil, with balancing). Writes tests/data/riccati/<family>.json,
each {"provenance": {...}, "cases": [{"name", "A", "B", "Q", "R", "N", "X", "notes"}]} with
matrices as lists of rows.

Run from the repository root with the system Python (it has numpy and scipy):
    /usr/bin/python3 scripts/make_riccati_reference.py
"""
import datetime
import json
import os
import sys

import numpy as np
import scipy
import scipy.linalg

OUT_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "riccati")
SEED = 20261213


def provenance(description):
    return {
        "tool": "scipy.linalg.solve_continuous_are(A, B, Q, R, e=None, s=N)",
        "scipy_version": scipy.__version__,
        "numpy_version": np.__version__,
        "python_version": sys.version.split()[0],
        "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "command": "/usr/bin/python3 scripts/make_riccati_reference.py",
        "seed": SEED,
        "description": description,
    }


def residual(A, B, Q, R, N, X):
    K = np.linalg.solve(R, B.T @ X + N.T)
    res = A.T @ X + X @ A - (X @ B + N) @ K + Q
    den = np.linalg.norm(Q) + 2 * np.linalg.norm(X @ A) + np.linalg.norm((X @ B + N) @ K)
    return np.linalg.norm(res) / den


def solve(A, B, Q, R, N):
    X = scipy.linalg.solve_continuous_are(A, B, Q, R, e=None, s=N)
    return 0.5 * (X + X.T)


def case(name, A, B, Q, R, N, X=None, notes=""):
    A, B, Q, R, N = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, Q, R, N))
    if X is None:
        X = solve(A, B, Q, R, N)
    K = np.linalg.solve(R, B.T @ X + N.T)
    poles = np.linalg.eigvals(A - B @ K)
    assert np.all(poles.real < 0), (name, poles)
    return {
        "name": name,
        "A": A.tolist(), "B": B.tolist(), "Q": Q.tolist(), "R": R.tolist(), "N": N.tolist(),
        "X": X.tolist(),
        "relative_residual_of_X": float(residual(A, B, Q, R, N, X)),
        "notes": notes,
    }


def random_cases(rng):
    # Random single-input systems are often nearly uncontrollable (huge X); "well-conditioned" is
    # enforced by redrawing until cond(X) < 1e3, which keeps the scipy reference accurate to
    # about 1e-13 relative.
    cases = []
    for n in range(2, 9):
        for m in (1, 2):
            while True:
                A = rng.standard_normal((n, n)) / np.sqrt(n)  # spectral radius about 1
                B = rng.standard_normal((n, m))
                C = rng.standard_normal((n, n))
                Qr = C.T @ C / n + 0.1 * np.eye(n)
                F = rng.standard_normal((m, m))
                R = F @ F.T + np.eye(m)
                N = 0.5 * rng.standard_normal((n, m))
                Q = Qr + N @ np.linalg.solve(R, N.T)  # keeps Q - N R^-1 N' = Qr definite
                Q = 0.5 * (Q + Q.T)
                X = solve(A, B, Q, R, N)
                if np.linalg.cond(X) < 1e3:
                    break
            cases.append(case(f"random_n{n}_m{m}", A, B, Q, R, N, X=X,
                              notes="A standard normal / sqrt(n), B standard normal; "
                                    "Q - N R^-1 N' = C'C/n + 0.1 I; redrawn until cond(X) < 1e3"))
    return cases


def frlq_case():
    # Paper design model A = [0 1; 0 -25], B = [0; 9]; first-order input weight
    # e/u = r (beta s + 1)/(alpha s + 1) realized as z' = (-z + u)/alpha,
    # e = r beta/alpha u + r (1 - beta/alpha) z; cost e^2 + q x1^2.
    alpha, beta, r, q = 0.02, 0.2, 1.0, 1000.0
    d = r * beta / alpha
    c = r * (1.0 - beta / alpha)
    A = np.array([[0, 1, 0], [0, -25, 0], [0, 0, -1 / alpha]])
    B = np.array([[0], [9], [1 / alpha]])
    Q = np.diag([q, 0, c * c])
    N = np.array([[0], [0], [c * d]])
    R = np.array([[d * d]])
    return [case("frlq_paper_alpha0.02_beta0.2_r1_q1000", A, B, Q, R, N,
                 notes="state [x1, x2, z]; Q = diag(q, 0, c^2), N = [0; 0; c d], R = d^2 with "
                       "d = r beta/alpha, c = r (1 - beta/alpha)")]


def badly_scaled_cases(rng):
    cases = []
    for n, exponents in ((3, [-6, 2, 10]), (4, [-6, -1, 4, 10]), (6, [-6, -3, 0, 3, 6, 10])):
        m = 1 if n < 6 else 2
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        C = rng.standard_normal((n, n))
        Qr = C.T @ C / n + 0.1 * np.eye(n)
        R = np.eye(m)
        N = 0.3 * rng.standard_normal((n, m))
        Q = Qr + N @ N.T
        X0 = solve(A, B, Q, R, N)
        T = np.diag(10.0 ** np.array(exponents, dtype=float))
        Ti = np.diag(10.0 ** -np.array(exponents, dtype=float))
        # State scaling x = T^-1 x_s... i.e. x_s = T^-1 x: A_s = T A T^-1? Use x = T x_s:
        # A_s = T^-1 A T, B_s = T^-1 B, Q_s = T Q T, N_s = T N, X_s = T X T (exact).
        As, Bs, Qs, Ns = Ti @ A @ T, Ti @ B, T @ Q @ T, T @ N
        Xs = T @ X0 @ T
        Xs = 0.5 * (Xs + Xs.T)
        direct = solve(As, Bs, Qs, R, Ns)
        entry = case(f"scaled_n{n}_exponents_{exponents[0]}_{exponents[-1]}", As, Bs, Qs, R, Ns,
                     X=Xs,
                     notes="X = T X0 T with X0 from scipy on the unscaled problem, T = diag(10^e), "
                           "e = " + str(exponents) + "; entries span about 1e-6..1e10 and more")
        entry["X_scipy_direct"] = direct.tolist()
        entry["scipy_direct_relative_error"] = float(
            np.linalg.norm(direct - Xs) / np.linalg.norm(Xs))
        cases.append(entry)
    return cases


def carex_cases():
    cases = []
    # CAREX (Benner, Laub, Mehrmann 1995/1999) example with Hamiltonian eigenvalues approaching
    # the imaginary axis as eps -> 0 (numbered 14 in the Modelica_LinearSystems2 transcription).
    # eps = 1e-6 (eigenvalues at 5e-13 from the axis) is refused by design; see the C++ test.
    for eps in (1e-2, 1e-4):
        A = np.array([[-eps, 1, 0, 0], [-1, -eps, 0, 0], [0, 0, eps, 1], [0, 0, -1, eps]])
        B = np.ones((4, 1))
        Q = np.ones((4, 4))
        cases.append(case(f"carex_near_axis_eps{eps:g}", A, B, Q, np.eye(1), np.zeros((4, 1)),
                          notes="A = blkdiag([-e 1; -1 -e], [e 1; -1 e]), B = 1, C = 1', Q = C'C"))
    # CAREX stiff example (numbered 13 there): entries of order 1/eps.
    for eps in (1e-3, 1e-6):
        A = np.array([[0, 0.4, 0, 0], [0, 0, 0.345, 0],
                      [0, -0.524 / eps, -0.465 / eps, 0.262 / eps], [0, 0, 0, -1 / eps]])
        B = np.array([[0], [0], [0], [1 / eps]])
        Q = np.diag([1.0, 0, 1, 0])
        cases.append(case(f"carex_stiff_eps{eps:g}", A, B, Q, np.eye(1), np.zeros((4, 1)),
                          notes="stiff: A(3:4,:) and B of order 1/eps"))
    return cases


def main():
    os.makedirs(OUT_DIR, exist_ok=True)
    rng = np.random.default_rng(SEED)
    families = {
        "random": (random_cases(rng), "random well-conditioned problems with cross term, n = 2..8"),
        "frlq_paper": (frlq_case(), "FRLQ augmented system of Lee & Rutherford (1999), Table 2"),
        "badly_scaled": (badly_scaled_cases(rng), "state-scaled problems with entries over 16+ "
                                                 "decades; X from the exact scaling relation"),
        "carex": (carex_cases(), "CAREX-style ill-conditioned examples (near-axis, stiff)"),
    }
    for name, (cases, description) in families.items():
        path = os.path.join(OUT_DIR, name + ".json")
        with open(path, "w") as f:
            json.dump({"provenance": provenance(description), "cases": cases}, f, indent=1)
            f.write("\n")
        worst = max(c["relative_residual_of_X"] for c in cases)
        print(f"{path}: {len(cases)} cases, worst relative residual of reference X {worst:.2e}")


if __name__ == "__main__":
    main()
