#!/usr/bin/python3
"""Extended-precision reference solutions of CARE and DARE benchmark collections.

Writes carex_mp.json, darex_mp.json, chains_mp.json, wide_spectrum_mp.json and refusals.json
next to this script (see README.md for the format and provenance).

Method. The data are generated in IEEE double (exactly the numbers the C++ tests pass to the
solver) and converted exactly to mpmath numbers; every reference is then the solution of THAT
double-precision problem, computed at mp.dps = 60 decimal digits:
  * start: scipy's double-precision solver (solve_continuous_are / solve_discrete_are); if it
    fails or its gain is not stabilizing, the stable eigenvectors of the Hamiltonian (CARE) in
    mpmath;
  * Newton-Kleinman (CARE) or Hewer (DARE) iterations in mpmath, each Lyapunov/Stein equation
    solved by Bartels-Stewart on the complex Schur form in mpmath (exact up to 60-digit rounding
    times the eigenvector condition), until the update is below 1e-45 relative;
  * acceptance: relative residual below 1e-30 at 60 digits and closed loop strictly stable.
Cases where no stabilizing solution exists are stored in refusals.json with the cause known by
construction (not computed), so the C++ test can check the solver names that cause.

Usage (from the repository root): /usr/bin/python3 tests/data/riccati/make_reference.py
Deterministic: numpy default_rng(20261217); only the date in `provenance` changes.
Examples taken from the published definitions: Abels & Benner, CAREX (SLICOT Working Note
1999-14) and DAREX (SLICOT WN 1999-16) as coded in SLICOT BB01AD / BB02AD; examples whose data
live in separate data files of the collection (CAREX 1.6, 2.9, 4.4; DAREX 1.5-1.8, 1.10, 1.11,
1.13) are not included.
"""
import datetime
import json
import math
import os
import sys

import mpmath
import numpy as np
import scipy
import scipy.linalg

mp = mpmath.mp
mp.dps = 60
HERE = os.path.dirname(os.path.abspath(__file__))
SEED = 20261217


# ----------------------------------------------------------------------------------------------
# mpmath helpers
def to_mp(M):
    M = np.atleast_2d(np.asarray(M, dtype=float))
    return mpmath.matrix([[mpmath.mpf(float(x)) for x in row] for row in M])


def to_float(M):
    return [[float(mpmath.re(M[i, j])) for j in range(M.cols)] for i in range(M.rows)]


def fnorm(M):
    return mpmath.sqrt(sum(abs(M[i, j]) ** 2 for i in range(M.rows) for j in range(M.cols)))


def sym(M):
    return (M + M.T) / 2


def real_part(M):
    return mpmath.matrix([[mpmath.re(M[i, j]) for j in range(M.cols)] for i in range(M.rows)])


def lyap_mp(Ac, C):
    """Solves Ac' X + X Ac + C = 0 (Ac Hurwitz): Bartels-Stewart on the complex Schur form
    Ac = U T U^H (robust for defective Ac, unlike diagonalisation):
    T^H Y + Y T = F, F = -U^H C U, Y = U^H X U, column by column (lower triangular systems)."""
    n = Ac.rows
    U, T = mp.schur(Ac)
    F = -(U.H * C * U)
    Y = mpmath.matrix(n, n)
    for j in range(n):
        f = [F[i, j] - sum(Y[i, k] * T[k, j] for k in range(j)) for i in range(n)]
        for i in range(n):
            acc = f[i] - sum(mpmath.conj(T[l, i]) * Y[l, j] for l in range(i))
            Y[i, j] = acc / (mpmath.conj(T[i, i]) + T[j, j])
    return sym(real_part(U * Y * U.H))


def stein_mp(Ac, C):
    """Solves X - Ac' X Ac - C = 0 (Ac Schur stable) on the complex Schur form Ac = U T U^H:
    Y - T^H Y T = F, column j: (I - t_jj T^H) y_j = f_j + T^H sum_{k<j} y_k t_kj."""
    n = Ac.rows
    U, T = mp.schur(Ac)
    F = U.H * C * U
    Y = mpmath.matrix(n, n)
    TH = T.H
    for j in range(n):
        s = mpmath.matrix(n, 1)
        for k in range(j):
            for i in range(n):
                s[i] += Y[i, k] * T[k, j]
        rhs = [F[i, j] + sum(TH[i, l] * s[l] for l in range(i + 1)) for i in range(n)]
        for i in range(n):  # (I - t_jj T^H) lower triangular
            acc = rhs[i] + T[j, j] * sum(TH[i, l] * Y[l, j] for l in range(i))
            Y[i, j] = acc / (1 - T[j, j] * TH[i, i])
    return sym(real_part(U * Y * U.H))


def msolve(M, rhs):
    """M^-1 rhs for a matrix right-hand side (mpmath's lu_solve takes vectors only)."""
    return mp.inverse(M) * rhs


def max_real_eig(M):
    return max(mpmath.re(e) for e in mp.eig(M, left=False, right=False))


def max_abs_eig(M):
    return max(abs(e) for e in mp.eig(M, left=False, right=False))


# ----------------------------------------------------------------------------------------------
# CARE  A'X + XA - (XB+N) R^-1 (B'X+N') + Q = 0
def care_residual(A, B, Q, R, N, X):
    K = msolve(R, B.T * X + N.T)
    XA = X * A
    quad = (X * B + N) * K
    res = XA + XA.T - quad + Q
    den = fnorm(Q) + 2 * fnorm(XA) + fnorm(quad)
    return fnorm(res) / den, K


def care_hamiltonian_mp(A, B, Q, R, N):
    n = A.rows
    Ri = mp.inverse(R)
    Ar = A - B * Ri * N.T
    G = B * Ri * B.T
    Qr = Q - N * Ri * N.T
    H = mpmath.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            H[i, j] = Ar[i, j]
            H[i, n + j] = -G[i, j]
            H[n + i, j] = -Qr[i, j]
            H[n + i, n + j] = -Ar[j, i]
    E, V = mp.eig(H)
    stable = [k for k in range(2 * n) if mpmath.re(E[k]) < 0]
    if len(stable) != n:
        raise RuntimeError("Hamiltonian: %d stable eigenvalues" % len(stable))
    U1 = mpmath.matrix(n, n)
    U2 = mpmath.matrix(n, n)
    for c, k in enumerate(stable):
        for i in range(n):
            U1[i, c] = V[i, k]
            U2[i, c] = V[n + i, k]
    return sym(real_part(U2 * mp.inverse(U1)))


def carex32_exact(n):
    """Closed-form solution of CAREX 3.2 (circulant, as in BB01AD), at mp.dps digits."""
    t = 2 * mpmath.pi / n
    c = [mpmath.cos(t * i) for i in range(n)]
    su = [-2 + 2 * ci + mpmath.sqrt(5 + 4 * ci * (ci - 2)) for ci in c]
    col = [sum(su[i] * mpmath.cos(t * i * j) for i in range(n)) / n for j in range(n)]
    X = mpmath.matrix(n, n)
    for i in range(n):
        for j in range(n):
            X[i, j] = col[(i - j) % n]
    return X


def care_reference(A, B, Q, R, N, exact=None):
    """Returns (X, K, relative residual, Newton steps, start) at mp.dps digits."""
    n, m = B.shape
    N = np.zeros((n, m)) if N is None else N
    Am, Bm, Qm, Rm, Nm = map(to_mp, (A, B, Q, R, N))
    if exact is not None:
        rel, K = care_residual(Am, Bm, Qm, Rm, Nm, exact)
        if rel > mpmath.mpf(10) ** (-30):
            raise RuntimeError("closed-form residual %s" % mpmath.nstr(rel, 3))
        return exact, K, rel, 0, "closed form"
    start = "scipy"
    X = None
    try:
        X0 = scipy.linalg.solve_continuous_are(A, B, Q, R, s=N)
        if np.all(np.isfinite(X0)):
            X = sym(to_mp(X0))
            K = msolve(Rm, Bm.T * X + Nm.T)
            if max_real_eig(Am - Bm * K) >= 0:
                X = None
    except Exception:
        X = None
    if X is None:
        start = "hamiltonian-mp"
        X = care_hamiltonian_mp(Am, Bm, Qm, Rm, Nm)
    K = msolve(Rm, Bm.T * X + Nm.T)
    steps = 0
    for steps in range(1, 40):
        Ac = Am - Bm * K
        C = Qm - Nm * K - K.T * Nm.T + K.T * Rm * K
        X_next = lyap_mp(Ac, C)
        change = fnorm(X_next - X) / fnorm(X_next)
        X = X_next
        K = msolve(Rm, Bm.T * X + Nm.T)
        if change < mpmath.mpf(10) ** (-45):
            break
    rel, K = care_residual(Am, Bm, Qm, Rm, Nm, X)
    if rel > mpmath.mpf(10) ** (-30):
        raise RuntimeError("reference residual %s" % mpmath.nstr(rel, 3))
    if max_real_eig(Am - Bm * K) >= 0:
        raise RuntimeError("reference closed loop not stable")
    return X, K, rel, steps, start


# ----------------------------------------------------------------------------------------------
# DARE  X = A'XA - (A'XB + N)(R + B'XB)^-1 (B'XA + N') + Q
def dare_residual(A, B, Q, R, N, X):
    S = R + B.T * X * B
    K = msolve(S, B.T * X * A + N.T)
    AXA = A.T * X * A
    quad = (A.T * X * B + N) * K
    res = AXA - quad + Q - X
    den = fnorm(X) + fnorm(AXA) + fnorm(quad) + fnorm(Q)
    return fnorm(res) / den, K


def dare_reference(A, B, Q, R, N, exact=None):
    n, m = B.shape
    N = np.zeros((n, m)) if N is None else N
    Am, Bm, Qm, Rm, Nm = map(to_mp, (A, B, Q, R, N))
    if exact is not None:
        # Closed-form solution (DAREX 4.1, nilpotent closed loop: diagonalisation unusable).
        X = to_mp(exact)
        rel, K = dare_residual(Am, Bm, Qm, Rm, Nm, X)
        if rel > mpmath.mpf(10) ** (-30):
            raise RuntimeError("exact solution residual %s" % mpmath.nstr(rel, 3))
        return X, K, rel, 0, "closed form"
    X0 = scipy.linalg.solve_discrete_are(A, B, Q, R, s=N)
    X = sym(to_mp(X0))
    K = msolve(Rm + Bm.T * X * Bm, Bm.T * X * Am + Nm.T)
    if max_abs_eig(Am - Bm * K) >= 1:
        raise RuntimeError("scipy DARE start not stabilizing")
    steps = 0
    for steps in range(1, 40):
        Ac = Am - Bm * K
        C = Qm - Nm * K - K.T * Nm.T + K.T * Rm * K
        X_next = stein_mp(Ac, C)
        change = fnorm(X_next - X) / fnorm(X_next)
        X = X_next
        K = msolve(Rm + Bm.T * X * Bm, Bm.T * X * Am + Nm.T)
        if change < mpmath.mpf(10) ** (-45):
            break
    rel, K = dare_residual(Am, Bm, Qm, Rm, Nm, X)
    if rel > mpmath.mpf(10) ** (-30):
        raise RuntimeError("reference residual %s" % mpmath.nstr(rel, 3))
    if max_abs_eig(Am - Bm * K) >= 1:
        raise RuntimeError("reference closed loop not stable")
    return X, K, rel, steps, "scipy"


# ----------------------------------------------------------------------------------------------
# CAREX (BB01AD). Each generator returns A, B, Q, R (N = 0).
def V3():
    return np.eye(3) - (2.0 / 3.0) * np.ones((3, 3))


def carex(group, num, par=None, size=None):
    if (group, num) == (1, 1):
        return np.array([[0, 1], [0, 0.]]), np.array([[0], [1.]]), np.diag([1, 2.]), np.eye(1)
    if (group, num) == (1, 2):
        return (np.array([[4, 3], [-4.5, -3.5]]), np.array([[1], [-1.]]),
                np.array([[9, 6], [6, 4.]]), np.eye(1))
    if (group, num) == (1, 3):
        A = np.array([[0, 1, 0, 0], [0, -1.89, 0.39, -5.53], [0, -0.034, -2.98, 2.43],
                      [0.034, -0.0011, -0.99, -0.21]])
        B = np.array([[0, 0], [0.36, -1.6], [-0.95, -0.032], [0.03, 0]])
        Q = np.array([[2.313, 2.727, 0.688, 0.023], [2.727, 4.271, 1.148, 0.323],
                      [0.688, 1.148, 0.313, 0.102], [0.023, 0.323, 0.102, 0.083]])
        return A, B, Q, np.eye(2)
    if (group, num) == (1, 4):
        A = np.zeros((8, 8))
        diag = [-0.991, -1.051, -1.118, -1.548, -1.640, -1.721, -1.823, -1.943]
        sup = [0.529, 0.596, 0.596, 0.718, 0.799, 0.901, 1.021]
        sub = [0.522, 0.522, 0.522, 0.922, 0.922, 0.922, 0.922]
        for i in range(8):
            A[i, i] = diag[i]
        for i in range(7):
            A[i, i + 1] = sup[i]
            A[i + 1, i] = sub[i]
        B = 0.001 * np.array([[3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
                              [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96]]).T
        Q1 = np.array([[0.5, 0, 0, 0.1], [0.1, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 0, 0.]])
        Q = np.block([[np.eye(4), Q1], [Q1.T, 0.1 * np.eye(4)]])
        return A, B, Q, np.eye(2)
    if (group, num) == (1, 5):
        A = np.array([
            [-4.019, 5.12, 0, 0, -2.082, 0, 0, 0, 0.87],
            [-0.346, 0.986, 0, 0, -2.34, 0, 0, 0, 0.97],
            [-7.909, 15.407, -4.069, 0, -6.45, 0, 0, 0, 2.68],
            [-21.816, 35.606, -0.339, -3.87, -17.8, 0, 0, 0, 7.39],
            [-60.196, 98.188, -7.907, 0.34, -53.008, 0, 0, 0, 20.4],
            [0, 0, 0, 0, 94.0, -147.2, 0, 53.2, 0],
            [0, 0, 0, 0, 0, 94.0, -147.2, 0, 0],
            [0, 0, 0, 0, 0, 12.8, 0, -31.6, 0],
            [0, 0, 0, 0, 12.8, 0, 0, 18.8, -31.6]])
        B = np.array([[0.010, 0.003, 0.009, 0.024, 0.068, 0, 0, 0, 0],
                      [-0.011, -0.021, -0.059, -0.162, -0.445, 0, 0, 0, 0],
                      [-0.151, 0, 0, 0, 0, 0, 0, 0, 0]]).T
        return A, B, np.eye(9), np.eye(3)
    e = par
    if (group, num) == (2, 1):
        return np.array([[1, 0], [0, -2.]]), np.array([[e], [0.]]), np.ones((2, 2)), np.eye(1)
    if (group, num) == (2, 2):
        A = np.array([[-0.1, 0], [0, -0.02]])
        B = np.array([[0.1, 0], [0.001, 0.01]])
        R = np.array([[1 + e, 1], [1, 1.]])
        c = np.array([[10, 100.]])
        return A, B, c.T @ c, R
    if (group, num) == (2, 3):
        return np.array([[0, e], [0, 0.]]), np.array([[0], [1.]]), np.eye(2), np.eye(1)
    if (group, num) == (2, 4):
        A = np.full((2, 2), 1.0) + e * np.eye(2)
        return A, np.eye(2), e * e * np.eye(2), np.eye(2)
    if (group, num) == (2, 5):
        A = np.array([[3 - e, 1], [4, 2 - e]])
        Q = np.array([[4 * e - 11, 2 * e - 5], [2 * e - 5, 2 * e - 2]])
        return A, np.ones((2, 1)), Q, np.eye(1)
    if (group, num) == (2, 6):
        V = V3()
        A = V @ (e * np.diag([1, 2, 3.])) @ V
        Q = V @ np.diag([1 / e, 1, e]) @ V
        Q = 0.5 * (Q + Q.T)
        return A, np.eye(3), Q, e * np.eye(3)
    if (group, num) == (2, 7):
        A = np.array([[0, 0.4, 0, 0], [0, 0, 0.345, 0], [0, -0.524 / e, -0.465 / e, 0.262 / e],
                      [0, 0, 0, -1 / e]])
        B = np.array([[0], [0], [0], [1 / e]])
        return A, B, np.diag([1, 0, 1, 0.]), np.eye(1)
    if (group, num) == (2, 8):
        A = np.array([[-e, 1, 0, 0], [-1, -e, 0, 0], [0, 0, e, 1], [0, 0, -1, e]])
        return A, np.ones((4, 1)), np.ones((4, 4)), np.eye(1)
    if (group, num) == (3, 1):
        l = size
        n = 2 * l - 1
        A = np.zeros((n, n))
        B = np.zeros((n, l))
        C = np.zeros((l - 1, n))
        for i in range(1, n + 1):
            if i % 2 == 1:
                A[i - 1, i - 1] = -1
                B[i - 1, (i + 1) // 2 - 1] = 1
            else:
                A[i - 1, i - 2] = 1
                A[i - 1, i] = -1
                C[i // 2 - 1, i - 1] = 1
        return A, B, 10 * C.T @ C, np.eye(l)
    if (group, num) == (3, 2):
        n = size
        A = -2 * np.eye(n) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)
        A[0, n - 1] = 1
        A[n - 1, 0] = 1
        return A, np.eye(n), np.eye(n), np.eye(n)
    if (group, num) == (4, 1):
        q, r = par
        n = size
        A = np.diag(np.ones(n - 1), 1)
        B = np.zeros((n, 1))
        B[n - 1, 0] = 1
        Q = np.zeros((n, n))
        Q[0, 0] = q
        return A, B, Q, np.array([[r]])
    if (group, num) == (4, 2):
        a, b, c, b1, b2, c1, c2 = par
        n = size
        ap = n + 1.0
        K = -a * ap * (-2 * np.eye(n) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1))
        K = -K  # stiffness matrix a (n+1) tridiag(1, -2, 1)
        M = (4 * np.eye(n) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / (6 * ap)
        A = np.linalg.solve(M, K)

        def hat(i, lo, hi):
            x1 = max((i - 1) / ap, lo)
            x2 = min((i + 1) / ap, hi)
            if x1 >= x2:
                return 0.0
            v = x2 - x1
            t = min(x2, i / ap)
            if x1 < t:
                v += ap * (t * t - x1 * x1) / 2 + i * (x1 - t)
            t = max(x1, i / ap)
            if t < x2:
                v -= ap * (x2 * x2 - t * t) / 2 + i * (t - x2)
            return v

        bvec = np.array([[b * hat(i, b1, b2)] for i in range(1, n + 1)])
        cvec = np.array([[c * hat(i, c1, c2) for i in range(1, n + 1)]])
        B = np.linalg.solve(M, bvec)
        return A, B, cvec.T @ cvec, np.eye(1)
    if (group, num) == (4, 3):
        mu, delta, kappa = par
        l = size
        n = 2 * l
        A = np.zeros((n, n))
        A[:l, l:] = np.eye(l)
        t = kappa / mu
        A[l, 0] = -t
        A[l, 1] = t
        A[n - 1, l - 2] = t
        A[n - 1, l - 1] = -t
        for i in range(2, l):
            A[l + i - 1, i - 1] = -2 * t
            A[l + i - 1, i] = t
            A[l + i - 1, i - 2] = t
        A[l:, l:] = -delta / mu * np.eye(l)
        B = np.zeros((n, 2))
        B[l, 0] = 1 / mu
        B[n - 1, 1] = -1 / mu
        return A, B, np.eye(n), np.eye(2)
    raise ValueError((group, num))


CAREX_NOTES = {
    (1, 1): "Laub 1979, Ex.1", (1, 2): "Laub 1979, Ex.2: uncontrollable-unobservable data",
    (1, 3): "Beale/Shafai 1989: L-1011 aircraft", (1, 4): "Bhattacharyya et al. 1983: "
    "binary distillation column", (1, 5): "Patnaik et al. 1980: tubular ammonia reactor",
    (2, 1): "Arnold/Laub 1984, Ex.1: (A,B) unstabilizable as eps -> 0",
    (2, 2): "Arnold/Laub 1984, Ex.3: R singular as eps -> 0",
    (2, 3): "Kenney/Laub/Wette 1989, Ex.2: ill conditioned for eps -> oo",
    (2, 4): "Bai/Qian 1994: ill-conditioned Hamiltonian for eps -> 0",
    (2, 5): "Laub 1992: H-infinity problem (Q indefinite), eigenvalues +/-eps +/-i",
    (2, 6): "Petkov et al. 1987: badly scaled Hamiltonian as eps -> oo",
    (2, 7): "Chow/Kokotovic 1976: magnetic tape control (stiff as eps -> 0)",
    (2, 8): "Arnold/Laub 1984, Ex.2: poor separation of closed-loop spectrum as eps -> 0",
    (3, 1): "Laub 1979, Ex.4: string of high speed vehicles",
    (3, 2): "Laub 1979, Ex.5: circulant matrices",
    (4, 1): "Laub 1979, Ex.6: ill-conditioned Riccati equation",
    (4, 2): "Rosen/Wang 1992: LQ control of 1-D heat flow",
    (4, 3): "Hench et al. 1995: coupled springs, dashpots and masses",
}

# (group, num, parameter, size, label) -- default first, then extreme values.
CAREX_CASES = [
    (1, 1, None, None, "default"), (1, 2, None, None, "default"), (1, 3, None, None, "default"),
    (1, 4, None, None, "default"), (1, 5, None, None, "default"),
    (2, 1, 1e-6, None, "default"), (2, 1, 1.0, None, "extreme"), (2, 1, 1e-12, None, "extreme"),
    (2, 2, 1e-8, None, "default"), (2, 2, 1.0, None, "extreme"), (2, 2, 1e-11, None, "extreme"),
    (2, 3, 1e6, None, "default"), (2, 3, 1e-6, None, "extreme"), (2, 3, 1e9, None, "extreme"),
    (2, 4, 1e-7, None, "default"), (2, 4, 1.0, None, "extreme"), (2, 4, 1e-12, None, "extreme"),
    (2, 5, 0.0, None, "default"), (2, 5, 1.0, None, "extreme"), (2, 5, 1e-6, None, "extreme"),
    (2, 6, 1e6, None, "default"), (2, 6, 1.0, None, "extreme"), (2, 6, 1e8, None, "extreme"),
    (2, 7, 1e-6, None, "default"), (2, 7, 1.0, None, "extreme"), (2, 7, 1e-9, None, "extreme"),
    (2, 8, 1e-6, None, "default"), (2, 8, 1.0, None, "extreme"), (2, 8, 1e-8, None, "extreme"),
    (3, 1, None, 20, "default"), (3, 1, None, 3, "extreme"),
    (3, 2, None, 64, "default"), (3, 2, None, 5, "extreme"),  # closed-form X
    (4, 1, (1.0, 1.0), 21, "default"), (4, 1, (1.0, 1e-4), 21, "extreme"),
    (4, 1, (1e4, 1.0), 12, "extreme"),
    # default parameters at n = 40 instead of 100 (60-digit Newton at n = 100 is too slow for
    # the shared machine; the parameters, not the size, make the example hard)
    (4, 2, (0.01, 1, 1, 0.2, 0.3, 0.2, 0.3), 40, "default"),
    (4, 2, (1.0, 1, 1, 0.2, 0.3, 0.2, 0.3), 20, "extreme"),
    (4, 3, (4.0, 4.0, 1.0), 20, "default"),  # n = 40 instead of 60, as for 4.2
    (4, 3, (1.0, 1e-2, 100.0), 10, "extreme"),
]

# CAREX parameter values with no stabilizing solution, with the cause known analytically.
CAREX_REFUSALS = [
    (2, 1, 0.0, None, "not stabilizable",
     "B = 0: the unstable mode 1 of A is uncontrollable"),
    (2, 3, 0.0, None, "not stabilizable", "A = 0: the mode x1 at 0 is uncontrollable"),
    (2, 4, 0.0, None, "not detectable",
     "Q = 0 and A has an eigenvalue 0 (imaginary axis) unobserved"),
    (2, 8, 0.0, None, "not stabilizable",
     "A has the double eigenvalue pair +-i with two Jordan blocks and one input"),
]


# ----------------------------------------------------------------------------------------------
# Lightly damped spring-mass chains with a motor (IIBM-like servo class).
def chain_model(rng, masses, zeta_range=(1e-4, 1e-2)):
    """Free chain of `masses` bodies coupled by springs/dampers, driven at body 1 by a motor
    whose force follows u through a first-order lag (electrical time constant). State
    [positions (l), velocities (l), motor force]: n = 2l + 1. Stiff: spring rates spread over
    four decades and a motor lag of 1e-4..1e-3 s against modes of a few Hz."""
    l = masses
    m = rng.uniform(0.2, 5.0, l)
    k = 10 ** rng.uniform(2, 6, l - 1)
    zeta = 10 ** rng.uniform(math.log10(zeta_range[0]), math.log10(zeta_range[1]), l - 1)
    c = 2 * zeta * np.sqrt(k * np.minimum(m[:-1], m[1:]))
    Kmat = np.zeros((l, l))
    Cmat = np.zeros((l, l))
    for i in range(l - 1):
        for M, v in ((Kmat, k[i]), (Cmat, c[i])):
            M[i, i] += v
            M[i + 1, i + 1] += v
            M[i, i + 1] -= v
            M[i + 1, i] -= v
    Minv = np.diag(1 / m)
    te = 10 ** rng.uniform(-4, -3)
    n = 2 * l + 1
    A = np.zeros((n, n))
    A[:l, l:2 * l] = np.eye(l)
    A[l:2 * l, :l] = -Minv @ Kmat
    A[l:2 * l, l:2 * l] = -Minv @ Cmat
    A[l, 2 * l] = 1 / m[0]
    A[2 * l, 2 * l] = -1 / te
    B = np.zeros((n, 1))
    B[2 * l, 0] = 1 / te
    return A, B


def chain_cases():
    rng = np.random.default_rng(SEED)
    cases = []
    for masses in (6, 6, 8, 10, 15):
        A, B = chain_model(rng, masses)
        n = A.shape[0]
        l = masses
        for w in (1e-2, 1.0, 1e4, 1e10):
            # load position weighted by w, motor-side position and all velocities lightly
            Q = np.zeros((n, n))
            Q[l - 1, l - 1] = w
            Q[0, 0] += 1e-2
            for i in range(l, 2 * l):
                Q[i, i] = 1e-4
            cases.append(("chain%d_w%.0e" % (n, w), A, B, Q, np.eye(1), None,
                          "spring-mass-damper chain, %d bodies, n = %d, load weight %g" %
                          (masses, n, w)))
    return cases


# ----------------------------------------------------------------------------------------------
# Q and R with eigenvalues over 12 decades.
def orthogonal(rng, n):
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def wide_spectrum_cases(dtype):
    rng = np.random.default_rng(SEED + (1 if dtype == "care" else 2))
    cases = []
    for trial in range(8):
        n = int(rng.integers(3, 9))
        m = int(rng.integers(1, 4))
        A = rng.standard_normal((n, n)) / math.sqrt(n)
        if dtype == "care":
            A += 0.5 * np.eye(n)  # some unstable modes
        else:
            A *= 1.1  # spectral radius around 1.1
        B = rng.standard_normal((n, m))
        qe = np.logspace(-6, 6, n) if trial % 2 == 0 else np.concatenate(
            [[1e-6, 1.0, 1e6], np.ones(n - 3)])
        U = orthogonal(rng, n)
        Q = U @ np.diag(qe) @ U.T
        Q = 0.5 * (Q + Q.T)
        if trial >= 4:
            re = np.logspace(-6, 6, m) if m > 1 else np.array([1e-6 if trial % 2 else 1e6])
            V = orthogonal(rng, m)
            R = V @ np.diag(re) @ V.T
            R = 0.5 * (R + R.T)
        else:
            R = np.eye(m)
        cases.append(("wide%d_n%d_m%d" % (trial, n, m), A, B, Q, R, None,
                      "Q eigenvalues %s, R eigenvalues %s" % (
                          "[1e-6..1e6]" if trial % 2 == 0 else "{1e-6, 1, 1e6, 1...}",
                          "identity" if trial < 4 else "[%g..%g]" % (
                              np.linalg.eigvalsh(R).min(), np.linalg.eigvalsh(R).max()))))
    return cases


# ----------------------------------------------------------------------------------------------
# DAREX (BB02AD), examples whose data are in the routine itself. N = S (cross term).
def darex(group, num, par=None, size=None):
    if (group, num) == (1, 1):  # R = 0 (singular)
        return (np.array([[2, -1], [1, 0.]]), np.array([[1], [0.]]), np.array([[0, 0], [0, 1.]]),
                np.zeros((1, 1)), None)
    if (group, num) == (1, 2):
        A = np.array([[0, 1], [0, -1.]])
        B = np.array([[1, 0], [2, 1.]])
        R = np.array([[9, 3], [3, 1.]])
        Q = np.array([[-4, -4], [-4, 7.]]) / 11
        S = np.array([[3, 1], [-1, 7.]])
        return A, B, Q, R, S
    if (group, num) == (1, 3):
        return (np.array([[0, 1], [0, 0.]]), np.array([[0], [1.]]), np.array([[1, 2], [2, 4.]]),
                np.eye(1), None)
    if (group, num) == (1, 4):
        A = np.array([[0, 0.1, 0], [0, 0, 0.01], [0, 0, 0.]])
        B = np.array([[1, 0], [0, 0], [0, 1.]])
        R = np.array([[0, 0], [0, 1.]])
        Q = np.diag([1e5, 1e3, -10.])
        return A, B, Q, R, None
    if (group, num) == (1, 9):
        n = 6
        A = np.zeros((n, n))
        A[0, 1] = A[1, 2] = A[3, 4] = A[4, 5] = 1
        B = np.zeros((n, 2))
        B[2, 0] = 1
        B[5, 1] = 1
        C = np.zeros((2, n))
        C[0, 0] = C[0, 1] = C[1, 3] = 1
        C[1, 4] = -1
        S = np.zeros((n, 2))
        S[0, 0] = S[1, 0] = S[3, 0] = 1
        S[4, 0] = -1
        return A, B, C.T @ C, np.diag([3, 1.]), S
    if (group, num) == (1, 12):
        n = 13
        A = np.zeros((n, n))
        for i in range(10):
            A[i, i + 1] = 1
        A[5, 6] = 0
        A[7, 8] = 0
        A[11, 11] = A[12, 12] = 1
        A[11, 0] = -3.318
        A[12, 0] = -1.5484
        A[5, 5] = 0.7788
        A[7, 6] = -0.4724
        A[12, 6] = 0.3981
        A[7, 7] = 1.3746
        A[12, 7] = 0.5113
        A[12, 8] = 5.7865
        A[10, 10] = 0.8071
        B = np.zeros((n, 2))
        B[5, 0] = 1
        B[7, 1] = 1
        C = np.zeros((4, n))
        C[0, 0] = 3.318
        C[1, 0] = 1.5484
        C[1, 6] = -0.3981
        C[1, 7] = -0.5113
        C[1, 8] = -5.7865
        C[2, 11] = 1
        C[3, 12] = 1
        W = np.diag([0.5, 5, 0.5, 5.])
        return A, B, C.T @ W @ C, np.diag([400, 700.]), None
    e = par
    if (group, num) == (2, 1):
        return (np.array([[4, 3], [-4.5, -3.5]]), np.array([[1], [-1.]]),
                np.array([[9, 6], [6, 4.]]), np.array([[e]]), None)
    if (group, num) == (2, 2):
        A = np.diag([0.9512, 0.9048])
        B = np.array([[4.877, 4.877], [-1.1895, 3.569]])
        return A, B, np.diag([0.005, 0.02]), np.diag([1 / (3 * e), 3 * e]), None
    if (group, num) == (2, 3):
        return (np.array([[0, e], [0, 0.]]), np.array([[0], [1.]]), np.eye(2), np.eye(1), None)
    if (group, num) == (2, 4):
        V = V3()
        A = V @ np.diag([0, 1, 3.]) @ V
        return A, np.eye(3), e * np.eye(3), e * np.eye(3), None
    if (group, num) == (2, 5):
        tau, D, K, r = par
        t = D / tau
        beta = K * t
        alpha = 1 - t
        n = 4
        A = np.zeros((n, n))
        A[0, 0] = alpha
        A[1:, :-1] = np.eye(n - 1)
        B = np.zeros((n, 1))
        B[0, 0] = beta
        C = np.zeros((1, n))
        C[0, 3] = 1
        return A, B, C.T @ C, np.array([[r]]), None
    if (group, num) == (4, 1):
        n = size
        A = np.diag(np.ones(n - 1), 1)
        B = np.zeros((n, 1))
        B[n - 1, 0] = 1
        return A, B, np.eye(n), np.array([[e]]), None
    raise ValueError((group, num))


DAREX_NOTES = {
    (1, 1): "Van Dooren 1981, Ex. II: singular R", (1, 2): "Ionescu/Weiss 1992: singular R, "
    "nonzero S", (1, 3): "Jonckheere 1981: (A,B) controllable, no solution X <= 0",
    (1, 4): "Sun 1998: R singular, Q non-definite", (1, 9): "Davison/Wang 1974: nonzero S",
    (1, 12): "Sima 1996, Ex. 2.6: paper machine model with disturbances",
    (2, 1): "Laub 1979, Ex. 2: uncontrollable-unobservable data",
    (2, 2): "Laub 1979, Ex. 3: increasingly ill-conditioned R", (2, 3): "increasingly badly "
    "scaled system as eps -> oo", (2, 4): "Petkov et al. 1989: increasingly bad scaling",
    (2, 5): "Pappas et al. 1980: process control of paper machine",
    (4, 1): "Pappas et al. 1980, Ex. 3",
}

DAREX_CASES = [
    (1, 3, None, None, "default"), (1, 9, None, None, "default"),
    (1, 12, None, None, "default"),
    (2, 1, 1e6, None, "default"), (2, 1, 1e-6, None, "extreme"), (2, 1, 1e12, None, "extreme"),
    (2, 2, 1e6, None, "default"), (2, 2, 1.0, None, "extreme"), (2, 2, 1e9, None, "extreme"),
    (2, 3, 1e6, None, "default"), (2, 3, 1.0, None, "extreme"), (2, 3, 1e8, None, "extreme"),
    (2, 4, 1e6, None, "default"), (2, 4, 1e-6, None, "extreme"), (2, 4, 1e12, None, "extreme"),
    ((2, 5), (1e8, 1.0, 1.0, 0.25), None, None, "default"),
    ((2, 5), (1e2, 1.0, 1.0, 0.25), None, None, "extreme"),
    ((2, 5), (1e12, 1.0, 1.0, 0.25), None, None, "extreme"),
    (4, 1, 1.0, 100, "default"), (4, 1, 1e-6, 30, "extreme"), (4, 1, 1e6, 30, "extreme"),
]

# DAREX examples with singular R (need the extended pencil; our solver requires R > 0).
DAREX_SINGULAR_R = [(1, 1), (1, 2), (1, 4)]


# ----------------------------------------------------------------------------------------------
def mat_list(M):
    return np.asarray(M, dtype=float).tolist()


def make_case(name, A, B, Q, R, N, notes, kind, exact=None):
    n, m = B.shape
    Nz = np.zeros((n, m)) if N is None else N
    if kind == "care":
        X, K, rel, steps, start = care_reference(A, B, Q, R, Nz, exact)
    else:
        X, K, rel, steps, start = dare_reference(A, B, Q, R, Nz, exact)
    print("  %-28s n=%3d m=%d  %s start, %d steps, residual %s" %
          (name, n, m, start, steps, mpmath.nstr(rel, 3)), flush=True)
    return {"name": name, "notes": notes, "A": mat_list(A), "B": mat_list(B), "Q": mat_list(Q),
            "R": mat_list(R), "N": mat_list(Nz), "X": to_float(X), "K": to_float(K),
            "reference_relative_residual": float(rel), "reference_newton_steps": steps,
            "reference_start": start}


def provenance(what):
    return {"generator": "tests/data/riccati/make_reference.py", "what": what,
            "mpmath": mpmath.__version__, "mp_dps": mp.dps, "scipy": scipy.__version__,
            "numpy": np.__version__, "python": sys.version.split()[0], "seed": SEED,
            "date": datetime.date.today().isoformat()}


def write(filename, what, cases, extra=None):
    data = {"provenance": provenance(what), "cases": cases}
    if extra:
        data.update(extra)
    with open(os.path.join(HERE, filename), "w") as f:
        json.dump(data, f, indent=None, separators=(",", ":"))
        f.write("\n")
    print("wrote %s (%d cases)" % (filename, len(cases)), flush=True)


def carex_name(group, num, par, size, label):
    p = "" if par is None else ("_eps%g" % par if not isinstance(par, tuple) else
                                "_" + "_".join("%g" % x for x in par[:3]))
    s = "" if size is None else "_n%d" % size
    return "carex%d.%d%s%s" % (group, num, p, s)


def main():
    only = sys.argv[1:]
    if not only or "carex" in only:
        cases = []
        for group, num, par, size, label in CAREX_CASES:
            A, B, Q, R = carex(group, num, par, size)
            exact = carex32_exact(size) if (group, num) == (3, 2) else None
            cases.append(make_case(carex_name(group, num, par, size, label), A, B, Q, R, None,
                                   "%s (%s parameter)" % (CAREX_NOTES[(group, num)], label),
                                   "care", exact))
        write("carex_mp.json", "CAREX (Abels & Benner 1999, SLICOT BB01AD) at default and "
              "extreme parameters", cases)
    if not only or "chains" in only:
        cases = [make_case(*c, kind="care") for c in chain_cases()]
        write("chains_mp.json", "stiff lightly damped spring-mass-damper chains with a motor "
              "lag (damping ratios 1e-4..1e-2), load weights 1e-2..1e10", cases)
    if not only or "wide" in only:
        cases = [make_case(*c, kind="care") for c in wide_spectrum_cases("care")]
        write("wide_spectrum_mp.json", "CARE with Q (and R) eigenvalues over 12 decades", cases)
        cases = [make_case(*c, kind="dare") for c in wide_spectrum_cases("dare")]
        write("wide_spectrum_dare_mp.json", "DARE with Q (and R) eigenvalues over 12 decades",
              cases)
    if not only or "darex" in only:
        cases = []
        for group, num, par, size, label in DAREX_CASES:
            if isinstance(group, tuple):
                (group, num), par = group, num
            A, B, Q, R, S = darex(group, num, par, size)
            name = "darex%d.%d%s%s" % (group, num, "" if par is None else "_%g" % (
                par if not isinstance(par, tuple) else par[0]),
                "" if size is None else "_n%d" % size)
            exact = np.diag(np.arange(1.0, size + 1)) if (group, num) == (4, 1) else None
            cases.append(make_case(name, A, B, Q, R, S, "%s (%s parameter)" % (
                DAREX_NOTES[(group, num)], label), "dare", exact))
        write("darex_mp.json", "DAREX (Abels & Benner 1999, SLICOT BB02AD) at default and "
              "extreme parameters", cases)
    if not only or "refusals" in only:
        refusals = []
        for group, num, par, size, cause, why in CAREX_REFUSALS:
            A, B, Q, R = carex(group, num, par, size)
            refusals.append({"name": carex_name(group, num, par, size, ""), "equation": "care",
                             "A": mat_list(A), "B": mat_list(B), "Q": mat_list(Q),
                             "R": mat_list(R), "N": mat_list(np.zeros(B.shape)),
                             "cause": cause, "why": why})
        for group, num in DAREX_SINGULAR_R:
            A, B, Q, R, S = darex(group, num)
            refusals.append({"name": "darex%d.%d" % (group, num), "equation": "dare",
                             "A": mat_list(A), "B": mat_list(B), "Q": mat_list(Q),
                             "R": mat_list(R),
                             "N": mat_list(np.zeros(B.shape) if S is None else S),
                             "cause": "R", "why": DAREX_NOTES[(group, num)] +
                             " (R singular: outside the solver's R > 0 contract)"})
        write("refusals.json", "problems without a stabilizing solution (cause known by "
              "construction) and DAREX problems outside the R > 0 contract", refusals)


if __name__ == "__main__":
    main()
