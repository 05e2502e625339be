#!/usr/bin/python3
"""numpy/scipy version of one DesignEvaluator::Evaluate (the C++ benchmark's
BM_EvaluateFrlqNoMargins), timed on the same machine.

One evaluation = FRLQ synthesis (general form with cross term, scipy.linalg.solve_continuous_are),
ZOH discretization of the controller (scipy.linalg.expm), the sampled-data closed loop against
the 13-state plant (plant ZOH precomputed once, as in the C++ constructor), closed-loop
eigenvalues (stability), a 1.5 s step at 1 kHz with scipy.signal.dlsim, step metrics
(settling into the band, overshoot, steady-state error, rise time, peak command) and the
steady-state amplitudes of the 36 rad/s disturbances from the closed-loop frequency response.

Usage: benchmark_evaluation_vs_scipy.py MODEL_JSON [REPEATS]
MODEL_JSON is written by the C++ benchmark (FRLQ_DUMP_MODEL=path); it holds the continuous truth
model (A, b, cp, cv) and the design model (A, B).
"""
import json
import sys
import time

import numpy as np
import scipy.linalg as la
import scipy.signal as sig


def zoh(A, B, T):
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = la.expm(M * T)
    return E[:n, :n], E[:n, n:]


def evaluate(model, Ad, bd, cp, cv, alpha, beta, r, q, T, horizon, travel, band, cpm, amp_fb, amp_fw):
    # --- synthesis: xa = [x; z], z' = -z/alpha + u, e = Cw z + Dw u with W = r(beta s+1)/(alpha s+1)
    A = model["design_A"]; B = model["design_B"]; C = np.array([[1.0, 0.0]])
    Aw = np.array([[-1.0 / alpha]]); Bw = np.array([[1.0]])
    Cw = np.array([[r * (1.0 / alpha - beta / alpha**2)]]); Dw = np.array([[r * beta / alpha]])
    Aa = la.block_diag(A, Aw); Ba = np.vstack([B, Bw])
    Q = la.block_diag(q * C.T @ C, Cw.T @ Cw); R = Dw.T @ Dw
    N = np.vstack([np.zeros((2, 1)), Cw.T @ Dw])
    X = la.solve_continuous_are(Aa, Ba, Q, R, s=N)
    K = np.linalg.solve(R, Ba.T @ X + N.T)  # 1x3
    Kx, Kz = K[:, :2], K[:, 2:]
    # --- controller: inputs [r, y_p, y_v]; u = Kx1 r - Kx1 y_p - Kx2 y_v - Kz z; z' = Aw z + Bw u
    Dc = np.array([[Kx[0, 0], -Kx[0, 0], -Kx[0, 1]]])
    Cc = -Kz
    Ac = Aw + Bw @ Cc
    Bc = Bw @ Dc
    Acd, Bcd = zoh(Ac, Bc, T)
    # --- sampled closed loop: state [x; xc], input r
    n = Ad.shape[0]
    dp, dv = Dc[0, 1], Dc[0, 2]
    Acl = np.block([[Ad + bd @ (dp * cp + dv * cv), bd @ Cc],
                    [Bcd[:, 1:2] @ cp + Bcd[:, 2:3] @ cv, Acd]])
    Bcl = np.vstack([bd * Dc[0, 0], Bcd[:, 0:1]])
    Ccl = np.vstack([np.hstack([cp, np.zeros((1, 1))]),
                     np.hstack([dp * cp + dv * cv, Cc])])
    Dcl = np.array([[0.0], [Dc[0, 0]]])
    poles = np.linalg.eigvals(Acl)
    stable = np.max(np.abs(poles)) < 1.0
    steps = int(np.floor(horizon / T + 1e-9)) + 1
    t = np.arange(steps) * T
    _, yout, _ = sig.dlsim((Acl, Bcl, Ccl, Dcl, T), np.full(steps, travel), t=t)
    y, u = yout[:, 0], yout[:, 1]
    # --- metrics against the commanded travel
    err = np.abs(y - travel)
    outside = np.nonzero(err > band)[0]
    settling = None
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] < steps - 1:
        k = outside[-1]
        e0, e1 = err[k] - band, err[k + 1] - band
        settling = t[k] + T * e0 / (e0 - e1)
    overshoot = max(0.0, (y.max() - travel) / travel)
    sse = err[-1]
    def first_cross(level):
        idx = np.nonzero(y >= level)[0]
        if idx.size == 0 or idx[0] == 0:
            return None
        k = idx[0]
        return t[k - 1] + T * (level - y[k - 1]) / (y[k] - y[k - 1])
    t10, t90 = first_cross(0.1 * travel), first_cross(0.9 * travel)
    rise = t90 - t10 if t10 is not None and t90 is not None else None
    peak_u = np.abs(u).max()
    # --- disturbance amplitudes at 36 rad/s (sampled loop at z = e^{jwT})
    z = np.exp(1j * 36.0 * T)
    zi = z * np.eye(n) - Ad
    P = np.linalg.solve(zi, bd)
    Pp, Pv = (cp @ P)[0, 0], (cv @ P)[0, 0]
    Cz = Cc @ np.linalg.solve(z * np.eye(Acd.shape[0]) - Acd, Bcd) + Dc
    rd = 1.0 - Cz[0, 1] * Pp - Cz[0, 2] * Pv
    fb = abs(Pp * Cz[0, 1] / rd) * amp_fb * cpm
    fw = abs(Pp / rd) * amp_fw * cpm
    return dict(K=K.ravel().tolist(), stable=bool(stable), settling=settling, overshoot=overshoot,
                sse=sse, rise=rise, peak_u=peak_u, fb_counts=fb, fw_counts=fw)


def main():
    model = json.load(open(sys.argv[1]))
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    for key in ("A", "b", "cp", "cv", "design_A", "design_B"):
        model[key] = np.array(model[key], dtype=float)
    T, horizon = 1e-3, 1.5
    travel, band, cpm = 0.5588, 3.175e-3, 20000.0 / 0.5588
    Ad, bd = zoh(model["A"], model["b"].reshape(-1, 1), T)  # precomputed once (design-independent)
    cp = model["cp"].reshape(1, -1); cv = model["cv"].reshape(1, -1)
    args = (model, Ad, bd, cp, cv, 0.02, 0.2, 1.0, 1000.0, T, horizon, travel, band, cpm,
            10000.0 / cpm, 1.0)
    result = evaluate(*args)
    start = time.perf_counter()
    for _ in range(repeats):
        evaluate(*args)
    elapsed = (time.perf_counter() - start) / repeats
    print(json.dumps({"scipy_us_per_evaluation": elapsed * 1e6, "repeats": repeats,
                      "numpy": np.__version__, "scipy": __import__("scipy").__version__,
                      "result": result}, default=float))


if __name__ == "__main__":
    main()
