#!/usr/bin/python3
"""Reference values for the FRLQ synthesis tests (tests/data/frlq/paper_table2_reference.json).

Solves the paper's design (Lee & Rutherford 1999, Section 4, Table 2: alpha = 0.02 s,
beta = 0.20 s, r = 1, q = 1000) with scipy.linalg.solve_continuous_are, independently of the C++
code, in two ways:
  * eq. (7): filter inverted, state [z; x], input e, Q = blkdiag(0, q C'C), R = 1;
  * general form: state [x; z_w], input u, z_w' = -z_w/alpha + u, e = Cw z_w + Dw u,
    Q = blkdiag(q C'C, Cw'Cw), N = [0; Cw'Dw], R = Dw^2 (solve_continuous_are with s=N).
for both design-model variants: rounded (A = [0 1; 0 -25], B = [0; 9]) and measured eq. (1)
(G(s) = 9.1095/(s(s + 25.133))). Run: /usr/bin/python3 scripts/make_frlq_reference.py
"""
import json
import platform
import sys

import numpy as np
import scipy
import scipy.linalg as la

ALPHA, BETA, R_SCALAR, Q_WEIGHT = 0.02, 0.20, 1.0, 1000.0


def design_model(a, b):
    A = np.array([[0.0, 1.0], [0.0, -a]])
    B = np.array([[0.0], [b]])
    C = np.array([[1.0, 0.0]])
    return A, B, C


def paper_equation7(A, B, C):
    c = (1.0 / R_SCALAR) * (1.0 / BETA - ALPHA / BETA**2)
    d = ALPHA / (R_SCALAR * BETA)
    n = A.shape[0]
    Ae = np.zeros((n + 1, n + 1))
    Ae[0, 0] = -1.0 / BETA
    Ae[1:, 0] = (B * c).ravel()
    Ae[1:, 1:] = A
    Be = np.vstack([[1.0], B * d])
    Q = np.zeros((n + 1, n + 1))
    Q[1:, 1:] = Q_WEIGHT * C.T @ C
    P = la.solve_continuous_are(Ae, Be, Q, np.eye(1))
    Ke = (Be.T @ P).ravel()
    U = d * Ke - np.array([c, 0.0, 0.0])
    poles = np.linalg.eigvals(Ae - Be @ Ke.reshape(1, -1))
    return dict(c=c, d=d, Ke=Ke, U=U, P=P, poles=poles)


def general_form(A, B, C):
    n = A.shape[0]
    Aw, Bw = -1.0 / ALPHA, 1.0
    Cw = R_SCALAR * (ALPHA - BETA) / ALPHA**2
    Dw = R_SCALAR * BETA / ALPHA
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[n, n] = Aw
    Ba = np.vstack([B, [[Bw]]])
    Q = np.zeros((n + 1, n + 1))
    Q[:n, :n] = Q_WEIGHT * C.T @ C
    Q[n, n] = Cw * Cw
    N = np.zeros((n + 1, 1))
    N[n, 0] = Cw * Dw
    R = np.array([[Dw * Dw]])
    X = la.solve_continuous_are(Aa, Ba, Q, R, s=N)
    K = np.linalg.solve(R, Ba.T @ X + N.T).ravel()
    poles = np.linalg.eigvals(Aa - Ba @ K.reshape(1, -1))
    residual = Aa.T @ X + X @ Aa - (X @ Ba + N) @ np.linalg.solve(R, Ba.T @ X + N.T) + Q
    return dict(K=K, X=X, poles=poles, residual=float(np.linalg.norm(residual)))


def sorted_poles(poles):
    poles = sorted(poles, key=lambda p: (round(p.real, 9), p.imag))
    return [[float(p.real), float(p.imag)] for p in poles]


def main():
    variants = {"rounded": (25.0, 9.0), "measured": (25.133, 9.1095)}
    out = {
        "provenance": {
            "script": "scripts/make_frlq_reference.py",
            "tool": "scipy.linalg.solve_continuous_are",
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "command": "/usr/bin/python3 scripts/make_frlq_reference.py",
        },
        "weights": {"alpha_s": ALPHA, "beta_s": BETA, "r": R_SCALAR, "q": Q_WEIGHT},
        "printed_table2": {"Kz": -17.595, "Kx": -1.002, "Kv": -1.002},
        "variants": {},
    }
    for name, (a, b) in variants.items():
        A, B, C = design_model(a, b)
        p7 = paper_equation7(A, B, C)
        gf = general_form(A, B, C)
        out["variants"][name] = {
            "A": A.tolist(), "B": B.ravel().tolist(), "C": C.ravel().tolist(),
            "paper_eq7": {
                "c": p7["c"], "d": p7["d"],
                "Kz": p7["Ke"][0], "Kx": p7["Ke"][1], "Kv": p7["Ke"][2],
                "Uz": p7["U"][0], "Ux": p7["U"][1], "Uv": p7["U"][2],
                "P": p7["P"].tolist(),
                "closed_loop_poles": sorted_poles(p7["poles"]),
            },
            "general_form": {
                "K_x": gf["K"][:2].tolist(), "K_zw": float(gf["K"][2]),
                "X": gf["X"].tolist(), "riccati_residual_fro": gf["residual"],
                "closed_loop_poles": sorted_poles(gf["poles"]),
            },
        }
    path = sys.argv[1] if len(sys.argv) > 1 else "tests/data/frlq/paper_table2_reference.json"
    with open(path, "w") as f:
        json.dump(out, f, indent=2)
        f.write("\n")
    for name, v in out["variants"].items():
        p = v["paper_eq7"]
        print(f"{name}: Kz={p['Kz']:.6f} Kx={p['Kx']:.6f} Kv={p['Kv']:.6f} | "
              f"Uz={p['Uz']:.6f} Ux={p['Ux']:.6f} Uv={p['Uv']:.6f} | poles {p['closed_loop_poles']}")
        print(f"   general form K_x={v['general_form']['K_x']} K_zw={v['general_form']['K_zw']}")


if __name__ == "__main__":
    main()
