#!/usr/bin/python3
"""The identification benchmark's numpy/scipy peer (scripts/benchmark_identification_vs_scipy.sh).

The 13-state IIBM axis-1 model (problems/iibm_axis1/model.yaml, grounded structure: the same
coordinates, belt segments, dampers and DC motor as frlq's MechanicalNetwork assembly, written
out by hand here) and the cost frlq identify minimises: per point, ln|H(p)/H_k| and
arg(H(p)/H_k) (wrapped), over theta = ln p for the six free parameters.

  make-data CSV SEED    draw a truth (every free parameter x U(0.6, 1.4) of Table 1), write a
                        300-point 0.1-500 Hz sweep with 2 % complex noise (re, im columns) and
                        print the truth as JSON
  fit CSV STARTS SEED   scipy.optimize.least_squares (trf, bounds, 2-point Jacobian) from STARTS
                        starts: the first at Table 1, the others log-uniform within a factor 1.5
                        of it; prints JSON (time, best cost, parameters, per-start costs)
The response is evaluated from one eigendecomposition of A per parameter set, the fastest numpy
form (a linear solve per frequency is ~2x slower).
"""
import json
import sys
import time

import numpy as np
import scipy
from scipy.optimize import least_squares

FREE = ["amplifier_gain", "b_m", "b_f", "L_a", "K_belt", "K_b"]
TABLE1 = {  # problems/iibm_axis1/model.yaml
    "J_m": 0.00396, "b_m": 7.12e-3, "R_a": 1.765, "L_a": 14.6e-3, "GR": 3.1, "K_e": 0.467,
    "K_t": 0.468, "R": 0.0508, "J_p": 1.46e-4, "b_p": 0.01472, "M": 14.97, "b_f": 76.099,
    "K_belt": 1.544e7, "L_segment": 0.6858, "L_return": 1.3716, "carriage_offset_m": 0.0,
    "M_1": 62.79, "M_2": 51.18, "M_3": 62.79, "K_b": 2.05e4, "b_b": 3.12e-4,
    "k_ground": 2.05e4, "b_ground": 3.12e-4, "amplifier_gain": 1.0,
}
BOUNDS = {"amplifier_gain": (0.1, 1000.0), "b_m": (7.12e-4, 0.3), "b_f": (0.1, 1000.0),
          "L_a": (1e-4, 0.1), "K_belt": (1e6, 1e9), "K_b": (1e3, 1e6)}


def state_space(p):
    """A (13x13), B (13), C (13) of u -> motor_position_m. Coordinates: motor, pulley2,
    carriage, beam3, beam1, beam2; state [q, q', i]."""
    GR, R = p["GR"], p["R"]
    n = 6
    M = np.diag([p["J_m"] + p["J_p"] / GR**2, p["J_p"], p["M"], p["M_3"], p["M_1"], p["M_2"]])
    K = np.zeros((n, n))
    C = np.zeros((n, n))

    def element(mat, i, ci, j, cj, k):  # energy 1/2 k (ci qi - cj qj)^2; j = None: ground
        c = np.zeros(n)
        c[i] += ci
        if j is not None:
            c[j] -= cj
        mat += k * np.outer(c, c)

    EA = p["K_belt"] * p["L_segment"]
    element(K, 2, 1.0, 0, R / GR, EA / (p["L_segment"] + p["carriage_offset_m"]))
    element(K, 1, R, 2, 1.0, EA / (p["L_segment"] - p["carriage_offset_m"]))
    element(K, 0, R / GR, 1, R, EA / p["L_return"])
    element(K, 3, 1.0, 4, 1.0, p["K_b"])
    element(K, 3, 1.0, 5, 1.0, p["K_b"])
    element(K, 4, 1.0, None, 0, p["k_ground"])
    element(K, 5, 1.0, None, 0, p["k_ground"])
    element(C, 0, 1.0, None, 0, p["b_m"] + p["b_p"] / GR**2)
    element(C, 1, 1.0, None, 0, p["b_p"])
    element(C, 2, 1.0, 3, 1.0, p["b_f"])
    element(C, 3, 1.0, 4, 1.0, p["b_b"])
    element(C, 3, 1.0, 5, 1.0, p["b_b"])
    element(C, 4, 1.0, None, 0, p["b_ground"])
    element(C, 5, 1.0, None, 0, p["b_ground"])
    b = np.zeros(n)
    b[0] = 1.0
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n + 1, 2 * n + 1))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -Minv @ K
    A[n:2 * n, n:2 * n] = -Minv @ C
    A[n:2 * n, 2 * n] = p["K_t"] * (Minv @ b)
    A[2 * n, n:2 * n] = -p["K_e"] * b / p["L_a"]
    A[2 * n, 2 * n] = -p["R_a"] / p["L_a"]
    B = np.zeros(2 * n + 1)
    B[2 * n] = p["amplifier_gain"] / p["L_a"]
    Cout = np.zeros(2 * n + 1)
    Cout[0] = R / GR
    return A, B, Cout


def response(values, omega):
    p = dict(TABLE1)
    p.update(dict(zip(FREE, values)))
    A, B, C = state_space(p)
    lam, V = np.linalg.eig(A)
    residue = (C @ V) * np.linalg.solve(V, B)
    return (residue[None, :] / (1j * omega[:, None] - lam[None, :])).sum(axis=1)


def residuals(theta, omega, inverse_data):
    q = response(np.exp(theta), omega) * inverse_data
    return np.concatenate([np.log(np.abs(q)), np.angle(q)])


def make_data(path, seed):
    rng = np.random.default_rng(seed)
    truth = [TABLE1[name] * rng.uniform(0.6, 1.4) for name in FREE]
    omega = 2 * np.pi * 0.1 * 5000.0 ** (np.arange(300) / 299.0)
    h = response(np.array(truth), omega)
    h = h * (1 + 0.02 * rng.standard_normal(300) + 0.02j * rng.standard_normal(300))
    with open(path, "w") as out:
        out.write("# 13-state IIBM (grounded), truth %s, 2 %% complex noise, seed %d; made by "
                  "scripts/benchmark_identification_vs_scipy.py (numpy %s)\n"
                  % (json.dumps(dict(zip(FREE, truth))), seed, np.__version__))
        out.write("omega_rad_s,re,im\n")
        for w, v in zip(omega, h):
            out.write("%.12g,%.12g,%.12g\n" % (w, v.real, v.imag))
    print(json.dumps(dict(zip(FREE, truth))))


def fit(path, starts, seed):
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=2)
    omega, h = data[:, 0], data[:, 1] + 1j * data[:, 2]
    inverse = 1.0 / h
    lower = np.log([BOUNDS[n][0] for n in FREE])
    upper = np.log([BOUNDS[n][1] for n in FREE])
    center = np.log([TABLE1[n] for n in FREE])
    rng = np.random.default_rng(seed)
    results = []
    t0 = time.process_time()
    for k in range(starts):
        x0 = center if k == 0 else center + rng.uniform(-np.log(1.5), np.log(1.5), len(FREE))
        x0 = np.clip(x0, lower + 1e-9, upper - 1e-9)
        r = least_squares(residuals, x0, bounds=(lower, upper), args=(omega, inverse),
                          method="trf", xtol=1e-10, ftol=1e-12, gtol=1e-14, max_nfev=2000)
        results.append((r.cost, r.x.tolist(), int(r.nfev)))
    elapsed = time.process_time() - t0
    best = min(results, key=lambda t: t[0])
    print(json.dumps({
        "numpy": np.__version__, "scipy": scipy.__version__, "starts": starts,
        "cpu_time_s": elapsed, "time_per_start_s": elapsed / starts,
        "best_cost": best[0], "best_parameters": dict(zip(FREE, np.exp(best[1]).tolist())),
        "start_costs": [r[0] for r in results], "function_evaluations": [r[2] for r in results],
    }))


if __name__ == "__main__":
    if sys.argv[1] == "make-data":
        make_data(sys.argv[2], int(sys.argv[3]))
    elif sys.argv[1] == "fit":
        fit(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    else:
        raise SystemExit("usage: make-data CSV SEED | fit CSV STARTS SEED")
