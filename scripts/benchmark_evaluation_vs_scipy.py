#!/usr/bin/python3
"""numpy/scipy version of one DesignEvaluator::Evaluate without margins (the C++ benchmark's
BM_EvaluateFrlq/<model>/<mode>/0), timed on the same machine, CPU time.

One evaluation = FRLQ synthesis (general form with cross term, scipy.linalg.solve_continuous_are),
the controller (ZOH-sampled by scipy.linalg.expm in the sampled-data mode), the closed loop
against the 13-state plant (plant ZOH precomputed once, as in the C++ constructor),
closed-loop eigenvalues (stability), a 1.5 s step at 1 kHz, step metrics (settling into the
band, overshoot, steady-state error, rise time, peak command) and the steady-state amplitudes of
the 36 rad/s disturbances from the closed-loop frequency response.

The step is computed the fastest way numpy allows (not scipy.signal.dlsim, which steps in
Python-level loops): with the reference as a state the loop is autonomous, w_{k+1} = Phi w_k
(continuous mode: Phi = expm(F T)), and the samples are taken in blocks,
    y_{aB+b} = (C Phi^{aB}) (Phi^b w_0),
where both factors are built by doubling (log2 of the block counts of matrix products), then one
matrix product gives all samples -- the same exact algorithm the C++ side uses.

Usage: benchmark_evaluation_vs_scipy.py MODELS_JSON [REPEATS]
MODELS_JSON is written by the C++ benchmark (FRLQ_DUMP_MODEL=path): the continuous truth models
"raw" and "calibrated" (A, b, cp, cv), the design model (design_A, design_B) and the spec numbers.
Prints JSON: CPU microseconds per evaluation for each model and mode, and the results.
"""
import json
import sys
import time

import numpy as np
import scipy
import scipy.linalg as la

T, HORIZON, OMEGA_D = 1e-3, 1.5, 36.0


def zoh(A, B, T):
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = la.expm(M * T)
    return E[:n, :n], E[:n, n:]


def blocked_outputs(Phi, w0, C, N):
    """y_k = C Phi^k w0, k < N, as (p, N): doubling for R = [Phi^b w0] and L = [C Phi^{aB}]."""
    R = w0.reshape(-1, 1)
    P = Phi
    while R.shape[1] * R.shape[1] < N:           # B ~ sqrt(N), a power of two
        R = np.hstack([R, P @ R])
        P = P @ P
    B = R.shape[1]
    blocks = -(-N // B)
    L = C
    Q = P                                        # Phi^B
    while L.shape[0] < blocks * C.shape[0]:
        L = np.vstack([L, L @ Q])
        Q = Q @ Q
    p = C.shape[0]
    Y = (L[: blocks * p] @ R).reshape(blocks, p, B).transpose(1, 0, 2).reshape(p, blocks * B)
    return Y[:, :N]


def evaluate(model, plant, design, alpha, beta, r, q, continuous):
    travel, band = model["travel_m"], model["band_m"]
    # --- synthesis: xa = [x; z], z' = -z/alpha + u, e = Cw z + Dw u with W = r(beta s+1)/(alpha s+1)
    A = design["A"]; Bm = design["B"]; C = np.array([[1.0, 0.0]])
    Aw = np.array([[-1.0 / alpha]]); Bw = np.array([[1.0]])
    Cw = np.array([[r * (1.0 / alpha - beta / alpha**2)]]); Dw = np.array([[r * beta / alpha]])
    Aa = la.block_diag(A, Aw); Ba = np.vstack([Bm, Bw])
    Q = la.block_diag(q * C.T @ C, Cw.T @ Cw); R = Dw.T @ Dw
    Nc = np.vstack([np.zeros((2, 1)), Cw.T @ Dw])
    X = la.solve_continuous_are(Aa, Ba, Q, R, s=Nc)
    K = np.linalg.solve(R, Ba.T @ X + Nc.T)  # 1x3
    Kx, Kz = K[:, :2], K[:, 2:]
    # --- controller [r, y_p, y_v] -> u: u = Kx1 r - Kx1 y_p - Kx2 y_v - Kz z; z' = Aw z + Bw u
    Dc = np.array([[Kx[0, 0], -Kx[0, 0], -Kx[0, 1]]])
    Cc = -Kz
    Ac = Aw + Bw @ Cc
    Bc = Bw @ Dc
    if not continuous:
        Ac, Bc = zoh(Ac, Bc, T)
    Ap, bp, cp, cv = plant["Ap"], plant["bp"], plant["cp"], plant["cv"]
    n, nc = Ap.shape[0], Ac.shape[0]
    m = n + nc + 1
    dr, dp, dv = Dc[0, 0], Dc[0, 1], Dc[0, 2]
    kx = dp * cp + dv * cv
    F = np.zeros((m, m))
    F[:n, :n] = Ap + bp @ kx
    F[:n, n:n + nc] = bp @ Cc
    F[:n, m - 1:] = dr * bp
    F[n:n + nc, :n] = Bc[:, 1:2] @ cp + Bc[:, 2:3] @ cv
    F[n:n + nc, n:n + nc] = Ac
    F[n:n + nc, m - 1:] = Bc[:, 0:1]
    poles = np.linalg.eigvals(F[:m - 1, :m - 1])
    stable = bool(np.max(poles.real) < 0.0) if continuous else bool(np.max(np.abs(poles)) < 1.0)
    if continuous:
        Phi = la.expm(F * T)
    else:
        Phi = F
        Phi[m - 1, m - 1] = 1.0
    steps = int(np.floor(HORIZON / T + 1e-9)) + 1
    Cout = np.zeros((2, m))
    Cout[0, :n] = cp                       # performance output = position
    Cout[1, :n] = kx
    Cout[1, n:n + nc] = Cc
    Cout[1, m - 1] = dr
    w0 = np.zeros(m); w0[m - 1] = travel
    y, u = blocked_outputs(Phi, w0, Cout, steps)
    t = np.arange(steps) * T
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
    # --- disturbance amplitudes at 36 rad/s (sampled loop at z = e^{jwT}, continuous at jw)
    s = np.exp(1j * OMEGA_D * T) if not continuous else 1j * OMEGA_D
    P = np.linalg.solve(s * np.eye(n) - Ap, bp)
    Pp, Pv = (cp @ P)[0, 0], (cv @ P)[0, 0]
    Cz = Cc @ np.linalg.solve(s * np.eye(nc) - Ac, Bc) + Dc
    rd = 1.0 - Cz[0, 1] * Pp - Cz[0, 2] * Pv
    fb = abs(Pp * Cz[0, 1] / rd) * 10000.0
    fw = abs(Pp / rd) * model["counts_per_metre"]
    return dict(K=K.ravel().tolist(), stable=stable, settling=settling, overshoot=overshoot,
                sse=float(sse), rise=rise, peak_u=float(peak_u), fb_counts=float(fb),
                fw_counts_per_volt=float(fw))


def main():
    model = json.load(open(sys.argv[1]))
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    design = {"A": np.array(model["design_A"], float), "B": np.array(model["design_B"], float)}
    out = {"numpy": np.__version__, "scipy": scipy.__version__, "repeats": repeats,
           "cpu_us_per_evaluation": {}, "result": {}}
    for name in ("raw", "calibrated"):
        m = model[name]
        A = np.array(m["A"], float); b = np.array(m["b"], float).reshape(-1, 1)
        cp = np.array(m["cp"], float).reshape(1, -1); cv = np.array(m["cv"], float).reshape(1, -1)
        for mode in ("sampled_data", "continuous"):
            continuous = mode == "continuous"
            if continuous:
                Ap, bp = A, b
            else:
                Ap, bp = zoh(A, b, T)  # precomputed once (design-independent)
            plant = {"Ap": Ap, "bp": bp, "cp": cp, "cv": cv}
            args = (model, plant, design, 0.02, 0.2, 1.0, 1000.0, continuous)
            result = evaluate(*args)
            start = time.process_time()
            for _ in range(repeats):
                evaluate(*args)
            elapsed = (time.process_time() - start) / repeats
            out["cpu_us_per_evaluation"][f"{name}/{mode}"] = elapsed * 1e6
            out["result"][f"{name}/{mode}"] = result
    print(json.dumps(out, default=float))


if __name__ == "__main__":
    main()
