#!/usr/bin/python3
"""`frlq evaluate` against an independent closed-loop simulation, on random plants.

An oracle that shares no code with frlq: the two-mass belt drive of problems/two_mass_belt
(motor + pulley, two belt spans, carriage; torque-mode amplifier) is written out here by hand
from its physics in numpy, discretized by the matrix exponential (scipy), closed with the
controller frlq wrote to controller.json, and simulated step by step. For DRAWS seeded random
draws (every physical parameter x U(0.6, 1.4), the carriage anywhere in +-0.2 m of mid-stroke;
random FRLQ weights and PD gains; the sampled-data controller at 1 or 2 kHz on even draws, the
continuous controller on odd ones) this checks, per design on the truth model:

  * stability: frlq's verdict equals the independent closed loop's (spectral radius < 1, or
    spectral abscissa < 0), and its spectral abscissa agrees to TOL_POLE;
  * for a stable loop: the position and command trajectories in step_responses.csv agree with
    the independent ones to the CSV's 8 significant digits (TOL_TRAJECTORY relative to the
    travel / the peak command); overshoot and peak command agree to TOL_METRIC; the settling
    time (absolute band) lies between the last sample outside the band and the next sample;
  * the verdict: frlq's spec_check entries for overshoot, settling, steady-state error and the
    command limit equal the independent checks of the spec's limits, and spec_met is never
    claimed when one of them fails.
An unstable loop must carry status `unstable` (never a success with numbers).

Usage: independent_evaluation_check.py FRLQ WORK_DIR [--draws N] [--seed S]
Exit status 0 when every check holds, 1 otherwise (each failure printed).
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
from scipy.linalg import expm

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
PROBLEM = os.path.join(ROOT, "problems", "two_mass_belt")

# problems/two_mass_belt/model.yaml, nominal values (this file's own copy: the oracle must not
# read frlq's model assembly).
NOMINAL = dict(J_m=3.0e-4, b_m=2.0e-4, r=0.02, K_u=1.0, m_c=8.0, b_c=15.0, EA=6.0e4,
               b_belt=16.0, L_span=0.5, position_offset_m=0.0)
# problems/two_mass_belt/spec.yaml
TRAVEL_M, SETTLING_S, BAND_M, OVERSHOOT_MAX, SSE_MAX_M, COMMAND_LIMIT_V = \
    0.3, 0.8, 1.0e-3, 0.05, 1.0e-3, 10.0
HORIZON_S = 1.5
OUTPUT_SAMPLE_S = 1e-3  # evaluation.sample_time_s default (continuous controller)

TOL_POLE = 1e-8          # spectral radius / abscissa, absolute (|z| ~ 1, Re s ~ 1..1e3)
TOL_TRAJECTORY = 2e-7    # CSV values have 8 significant digits: 5e-9 of 0.3 m
TOL_METRIC = 1e-6        # overshoot fraction (absolute), peak command (relative)


def plant(p):
    """States theta, theta', x, x'; outputs carriage position and velocity; input u (V)."""
    k = p["EA"] / (p["L_span"] + p["position_offset_m"]) + \
        p["EA"] / (p["L_span"] - p["position_offset_m"])
    J, m, r, bb = p["J_m"], p["m_c"], p["r"], p["b_belt"]
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    # Stretch s = x - r theta. J theta'' = K_u u - b_m theta' + r (k s + b_belt s').
    A[1] = [-r * r * k / J, (-p["b_m"] - r * r * bb) / J, r * k / J, r * bb / J]
    # m x'' = -k s - b_belt s' - b_c x'.
    A[3] = [k * r / m, bb * r / m, -k / m, (-bb - p["b_c"]) / m]
    B = np.array([[0.0], [p["K_u"] / J], [0.0], [0.0]])
    C = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    return A, B, C


def matrices(entry):
    """controller.json state space -> (A, B, C, D) as 2-D arrays (empty state allowed)."""
    D = np.array(entry["D"], dtype=float).reshape(1, 3)
    n = len(entry["state_names"])
    A = np.array(entry["A"], dtype=float).reshape(n, n)
    B = np.array(entry["B"], dtype=float).reshape(n, 3)
    C = np.array(entry["C"], dtype=float).reshape(1, n)
    return A, B, C, D


def closed_loop(Ap, Bp, Cp, Ac, Bc, Cc, Dc):
    """x' (or x+) = M x + N r for the state (plant, controller), e = [r, y]."""
    n, nc = Ap.shape[0], Ac.shape[0]
    Dr, Dy = Dc[:, :1], Dc[:, 1:]
    Br, By = Bc[:, :1], Bc[:, 1:]
    M = np.block([[Ap + Bp @ Dy @ Cp, Bp @ Cc], [By @ Cp, Ac]]) if nc else Ap + Bp @ Dy @ Cp
    N = np.vstack([Bp @ Dr, Br]) if nc else Bp @ Dr
    return M, N


def simulate(p, controller, servo_rate_hz):
    """Returns (t, position, command, stable, spectral value) of the reference step."""
    Ap, Bp, Cp = plant(p)
    n = Ap.shape[0]
    Ac, Bc, Cc, Dc = matrices(controller)
    if servo_rate_hz > 0:
        T = 1.0 / servo_rate_hz
        E = expm(np.block([[Ap, Bp], [np.zeros((1, n + 1))]]) * T)
        M, N = closed_loop(E[:n, :n], E[:n, n:], Cp, Ac, Bc, Cc, Dc)
        spectral = max(abs(np.linalg.eigvals(M)))
        stable = spectral < 1.0
    else:
        T = OUTPUT_SAMPLE_S
        Mc, Nc = closed_loop(Ap, Bp, Cp, Ac, Bc, Cc, Dc)
        spectral = max(np.linalg.eigvals(Mc).real)
        stable = spectral < 0.0
        m = Mc.shape[0]
        E = expm(np.block([[Mc, Nc], [np.zeros((1, m + 1))]]) * T)
        M, N = E[:m, :m], E[:m, m:]
    steps = int(round(HORIZON_S / T))
    z = np.zeros(M.shape[0])
    t, y, u = [], [], []
    for k in range(steps + 1):
        x, xc = z[:n], z[n:]
        e = np.concatenate([[TRAVEL_M], Cp @ x])
        t.append(k * T)
        y.append(x[2])
        u.append(float((Cc @ xc if Cc.size else 0.0) + Dc @ e))
        z = M @ z + N[:, 0] * TRAVEL_M
    return np.array(t), np.array(y), np.array(u), stable, spectral


def draw(rng, index):
    p = dict(NOMINAL)
    for name in ("J_m", "b_m", "K_u", "m_c", "b_c", "EA", "b_belt"):
        p[name] = NOMINAL[name] * rng.uniform(0.6, 1.4)
    p["position_offset_m"] = rng.uniform(-0.2, 0.2)
    alpha = math.exp(rng.uniform(math.log(0.003), math.log(0.05)))
    frlq_weights = dict(alpha_s=alpha, beta_s=alpha * math.exp(rng.uniform(math.log(2), math.log(50))),
                        r=1.0, q=math.exp(rng.uniform(math.log(1e2), math.log(1e6))))
    pd = dict(kp_per_m=rng.uniform(20.0, 400.0), kd_per_m_s=rng.uniform(1.0, 30.0))
    rate = [1000, 2000][index // 2 % 2] if index % 2 == 0 else 0
    return p, frlq_weights, pd, rate


def run_frlq(frlq, work, index, p, frlq_weights, pd, rate):
    folder = os.path.join(work, "draw%02d" % index)
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    with open(os.path.join(folder, "parameters.yaml"), "w") as f:
        f.write("parameters:\n" + "".join("  %s: %.17g\n" % kv for kv in p.items()))
    config = os.path.join(folder, "evaluate.yaml")
    with open(config, "w") as f:
        f.write("description: independent check draw %d\n" % index)
        f.write("output_directory: %s\n" % os.path.join(folder, "out"))
        f.write("problem: %s\nparameters_file: %s\n" % (PROBLEM, os.path.join(folder, "parameters.yaml")))
        f.write("design_model: rigid\n")
        f.write("evaluation: {servo_rate_hz: %d, discretization: zoh, horizon_s: %g}\n" % (rate, HORIZON_S))
        f.write("pd:\n  gains: {kp_per_m: %.17g, kd_per_m_s: %.17g}\n" % (pd["kp_per_m"], pd["kd_per_m_s"]))
        f.write("designs:\n  - {name: frlq, alpha_s: %.17g, beta_s: %.17g, r: 1.0, q: %.17g}\n" %
                (frlq_weights["alpha_s"], frlq_weights["beta_s"], frlq_weights["q"]))
    run = subprocess.run([frlq, "evaluate", config, "--quiet"], capture_output=True, text=True)
    if run.returncode not in (0, 1):
        return None, "frlq evaluate exit %d: %s" % (run.returncode, run.stderr[-400:])
    return os.path.join(folder, "out"), None


def check_draw(out, p, rate, label):
    failures = []
    result = json.load(open(os.path.join(out, "result.json")))
    controllers = {c["design"]: c for c in json.load(open(os.path.join(out, "controller.json")))}
    rows = list(csv.DictReader(open(os.path.join(out, "step_responses.csv"))))
    counts = {"stable": 0, "unstable": 0, "spec_met": 0}
    # `truth` is the problem's model at its nominal parameters, `truth_calibrated` the same model
    # with the draw's parameter file.
    for model, params in (("truth", NOMINAL), ("truth_calibrated", p)):
        if model not in result["models"]:
            failures.append("%s: no model %s in result.json" % (label, model))
            continue
        for design, entry in result["models"][model]["designs"].items():
            failures += check_design(entry["evaluation"], "%s %s %s" % (label, model, design),
                                     "%s_%s" % (model, design), controllers[design], params,
                                     rate, rows, counts)
    return failures, counts


def check_design(ev, where, column_stem, controllers_entry, p, rate, rows, counts):
    """Checks one design on one truth model; appends to counts; returns the failures."""
    failures = []
    controller = controllers_entry["sampled" if rate > 0 else "continuous"]
    t, y, u, stable, spectral = simulate(p, controller, rate)
    if stable != (ev["stability"] != "unstable"):
        failures.append("%s: frlq says %s, independent spectral value %.12g" %
                        (where, ev["stability"], spectral))
        return failures
    if abs(ev["spectral_abscissa"] - spectral) > TOL_POLE:
        failures.append("%s: spectral value %.12g, independent %.12g" %
                        (where, ev["spectral_abscissa"], spectral))
    if not stable:
        counts["unstable"] += 1
        if ev["status"] != "unstable":
            failures.append("%s: unstable loop with status %s" % (where, ev["status"]))
        return failures
    counts["stable"] += 1
    column = column_stem + "_position_m"
    if column in rows[0]:
        csv_t = np.array([float(r["time_s"]) for r in rows])
        csv_y = np.array([float(r[column]) for r in rows])
        csv_u = np.array([float(r[column_stem + "_command_v"]) for r in rows])
        y_i = np.interp(csv_t, t, y)
        u_i = np.interp(csv_t, t, u)
        dy = np.max(abs(csv_y - y_i)) / TRAVEL_M
        du = np.max(abs(csv_u - u_i)) / max(np.max(abs(u)), 1e-12)
        if dy > TOL_TRAJECTORY or du > TOL_TRAJECTORY:
            failures.append("%s: trajectory differs: position %.2e, command %.2e (relative)" %
                            (where, dy, du))
    else:
        failures.append("%s: no column %s in step_responses.csv" % (where, column))
    step = ev["step"]
    overshoot = max(0.0, np.max(y) / TRAVEL_M - 1.0)
    peak_u = np.max(abs(u))
    if abs(step["overshoot_fraction"] - overshoot) > TOL_METRIC:
        failures.append("%s: overshoot %.9g, independent %.9g" %
                        (where, step["overshoot_fraction"], overshoot))
    if abs(step["peak_command_v"] - peak_u) > TOL_METRIC * peak_u:
        failures.append("%s: peak command %.9g, independent %.9g" %
                        (where, step["peak_command_v"], peak_u))
    outside = np.nonzero(abs(y - TRAVEL_M) > BAND_M)[0]
    settled = outside.size == 0 or outside[-1] < len(y) - 1
    ts = step.get("settling_time_absolute_s")
    if settled and outside.size:
        last = t[outside[-1]]
        step_s = t[1] - t[0]
        if ts is None or not (last - 1e-12 <= ts <= last + step_s + 1e-12):
            failures.append("%s: settling time %s, independent: last sample outside the band "
                            "at %.6f s" % (where, ts, last))
    sse = abs(y[-1] - TRAVEL_M)
    independent = {
        "overshoot_ok": overshoot <= OVERSHOOT_MAX,
        "command_limit_ok": peak_u <= COMMAND_LIMIT_V,
        "settled_in_time": settled and (outside.size == 0 or t[outside[-1]] < SETTLING_S),
        "steady_state_ok": sse <= SSE_MAX_M,
    }
    check = ev["spec_check"]
    for key, value in independent.items():
        # Skip verdicts within rounding of their limit (the two sides may round differently).
        near = {"overshoot_ok": abs(overshoot - OVERSHOOT_MAX) < 1e-9,
                "command_limit_ok": abs(peak_u - COMMAND_LIMIT_V) < 1e-9 * COMMAND_LIMIT_V,
                "settled_in_time": outside.size and abs(t[outside[-1]] - SETTLING_S) <= t[1] - t[0],
                "steady_state_ok": abs(sse - SSE_MAX_M) < 1e-12}[key]
        if not near and check.get(key) != value:
            failures.append("%s: spec_check.%s = %s, independent %s" %
                            (where, key, check.get(key), value))
    if ev.get("spec_met"):
        counts["spec_met"] += 1
        if not all(independent.values()):
            failures.append("%s: spec_met claimed, independent checks %s" % (where, independent))
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("frlq")
    parser.add_argument("work_dir")
    parser.add_argument("--draws", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    os.makedirs(args.work_dir, exist_ok=True)
    failures, totals = [], {"stable": 0, "unstable": 0, "spec_met": 0}
    for index in range(args.draws):
        p, frlq_weights, pd, rate = draw(rng, index)
        label = "draw %d (%s)" % (index, "%d Hz" % rate if rate else "continuous")
        out, error = run_frlq(args.frlq, args.work_dir, index, p, frlq_weights, pd, rate)
        if error:
            failures.append("%s: %s" % (label, error))
            continue
        found, counts = check_draw(out, p, rate, label)
        failures += found
        for key in totals:
            totals[key] += counts[key]
    print("independent evaluation check: %d draws, %d stable and %d unstable truth loops, %d "
          "spec_met claims; %d failures" % (args.draws, totals["stable"], totals["unstable"],
                                            totals["spec_met"], len(failures)))
    for f in failures:
        print("  FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
