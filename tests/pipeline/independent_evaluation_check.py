#!/usr/bin/python3
"""`frlq evaluate` against an independent closed-loop simulation, on random plants.

An oracle that shares no code with frlq's loop: the plant is discretized by the matrix
exponential (scipy), closed with the controller frlq wrote to controller.json, simulated step by
step, and judged here. Plants:
  * two_mass_belt (default): the belt drive of problems/two_mass_belt (motor + pulley, two belt
    spans, carriage; torque-mode amplifier) written out by hand from its physics in numpy, so
    the model assembly is checked too; every physical parameter x U(0.6, 1.4), the carriage
    anywhere in +-0.2 m of mid-stroke;
  * iibm_axis1: the 13-state IIBM model, its state space taken from the frlq Python module
    (--python-module-dir; the assembly has its own independent reference test) at parameters
    x U(0.7, 1.3) (geometry and gear ratio fixed, the carriage anywhere in +-0.25 m): the stiff,
    lightly damped case of the fast sampled-data propagation.
For DRAWS seeded random draws (random FRLQ weights and PD gains; the sampled-data controller at
1 or 2 kHz on even draws, the continuous controller on odd ones) this checks, per design on the
nominal and on the drawn truth model:

  * stability: frlq's verdict equals the independent closed loop's (spectral radius < 1, or
    spectral abscissa < 0) unless the dominant eigenvalue is within its rounding bound of the
    boundary, and its spectral value agrees to TOL_POLE or POLE_BOUND_FACTOR times that bound
    (kappa eps ||M||, kappa the eigenvalue's condition number);
  * for a stable loop: the position and command trajectories in step_responses.csv agree with
    the independent ones to the CSV's 8 significant digits (TOL_TRAJECTORY relative to the
    travel / the peak command); overshoot and peak command agree to TOL_METRIC; the settling
    time (absolute band) lies between the last sample outside the band and the next sample;
  * the verdict: frlq's spec_check entries for overshoot, settling, steady-state error and the
    command limit equal the independent checks of the spec's limits, and spec_met is never
    claimed when one of them fails.
An unstable loop must carry status `unstable` (never a success with numbers).

Usage: independent_evaluation_check.py FRLQ WORK_DIR [--draws N] [--seed S]
           [--problem two_mass_belt|iibm_axis1] [--python-module-dir DIR]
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
from scipy.linalg import eig, expm

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
# Each problem's nominal values and spec limits are this file's own copies (of model.yaml and
# spec.yaml): the oracle must not read them through frlq.
TWO_MASS_NOMINAL = dict(J_m=3.0e-4, b_m=2.0e-4, r=0.02, K_u=1.0, m_c=8.0, b_c=15.0, EA=6.0e4,
                        b_belt=16.0, L_span=0.5, position_offset_m=0.0)
SPECS = {
    # travel, settling time, band, overshoot, steady-state error, command limit
    "two_mass_belt": dict(travel=0.3, settling=0.8, band=1.0e-3, overshoot=0.05, sse=1.0e-3,
                          command=10.0),
    "iibm_axis1": dict(travel=0.5588, settling=0.5, band=3.175e-3, overshoot=0.05, sse=3.175e-3,
                       command=10.0),
}
HORIZON_S = 1.5
OUTPUT_SAMPLE_S = 1e-3  # evaluation.sample_time_s default (continuous controller)

TOL_POLE = 1e-8          # spectral radius / abscissa, absolute (|z| ~ 1, Re s ~ 1..1e3), or
POLE_BOUND_FACTOR = 10.0  # this times the eigenvalue's rounding bound, whichever is larger
TOL_TRAJECTORY = 2e-7    # CSV values have 8 significant digits: 5e-9 of 0.3 m
TOL_METRIC = 1e-6        # overshoot fraction (absolute), peak command (relative)


def two_mass_plant(p):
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


def simulate(plant, controller, servo_rate_hz, travel):
    """Returns (t, position, command, stable, spectral value) of the reference step.
    plant = (A, B, C) with C's rows the fed-back position and velocity."""
    Ap, Bp, Cp = plant
    n = Ap.shape[0]
    Ac, Bc, Cc, Dc = matrices(controller)
    if servo_rate_hz > 0:
        T = 1.0 / servo_rate_hz
        E = expm(np.block([[Ap, Bp], [np.zeros((1, n + 1))]]) * T)
        M, N = closed_loop(E[:n, :n], E[:n, n:], Cp, Ac, Bc, Cc, Dc)
        spectral, bound = dominant_eigenvalue(M, abs)
        stable = spectral < 1.0
    else:
        T = OUTPUT_SAMPLE_S
        Mc, Nc = closed_loop(Ap, Bp, Cp, Ac, Bc, Cc, Dc)
        spectral, bound = dominant_eigenvalue(Mc, np.real)
        stable = spectral < 0.0
        m = Mc.shape[0]
        E = expm(np.block([[Mc, Nc], [np.zeros((1, m + 1))]]) * T)
        M, N = E[:m, :m], E[:m, m:]
    steps = int(round(HORIZON_S / T))
    z = np.zeros(M.shape[0])
    t, y, u = [], [], []
    for k in range(steps + 1):
        x, xc = z[:n], z[n:]
        measured = Cp @ x
        e = np.concatenate([[travel], measured])
        t.append(k * T)
        y.append(measured[0])
        u.append(float((Cc @ xc if Cc.size else 0.0) + Dc @ e))
        z = M @ z + N[:, 0] * travel
    return np.array(t), np.array(y), np.array(u), stable, spectral, bound


def dominant_eigenvalue(M, measure):
    """(largest measure(eigenvalue), first-order rounding bound kappa eps ||M||_2 of it): the
    eigenvalue's condition number kappa = ||y|| ||x|| / |y^H x| from its left and right vectors.
    A stiff 13-state loop under a large PD gain has kappa ~ 1e5: two correct eigensolvers then
    differ by far more than eps."""
    w, left, right = eig(M, left=True, right=True)
    i = int(np.argmax(measure(w)))
    kappa = np.linalg.norm(left[:, i]) * np.linalg.norm(right[:, i]) / \
        max(abs(np.vdot(left[:, i], right[:, i])), 1e-300)
    return float(measure(w[i])), kappa * np.finfo(float).eps * np.linalg.norm(M, 2)


def log_uniform(rng, low, high):
    return math.exp(rng.uniform(math.log(low), math.log(high)))


def log_uniform_weights(rng, alpha_range, q_range):
    """FRLQ weights alpha in alpha_range (s), beta/alpha in [2, 50], q in q_range; r = 1."""
    alpha = log_uniform(rng, *alpha_range)
    return dict(alpha_s=alpha, beta_s=alpha * log_uniform(rng, 2.0, 50.0),
                q=log_uniform(rng, *q_range))


class TwoMassBelt:
    """problems/two_mass_belt with the plant written out here (two_mass_plant)."""
    name, design_model = "two_mass_belt", "rigid"

    def nominal(self):
        return dict(TWO_MASS_NOMINAL)

    def draw_parameters(self, rng):
        p = self.nominal()
        for name in ("J_m", "b_m", "K_u", "m_c", "b_c", "EA", "b_belt"):
            p[name] *= rng.uniform(0.6, 1.4)
        p["position_offset_m"] = rng.uniform(-0.2, 0.2)
        return p

    def plant(self, parameters):
        return two_mass_plant(parameters)

    def draw_designs(self, rng):
        frlq_weights = log_uniform_weights(rng, (0.003, 0.05), (1e2, 1e6))
        pd = dict(kp_per_m=rng.uniform(20.0, 400.0), kd_per_m_s=rng.uniform(1.0, 30.0))
        return frlq_weights, pd


class IibmAxis:
    """problems/iibm_axis1, its state space from the frlq Python module."""
    name, design_model = "iibm_axis1", "rounded"
    # Geometry, gear ratio and the position are not scaled (the position is drawn on its own).
    FIXED = {"GR", "R", "L_segment", "L_return", "carriage_offset_m"}

    def __init__(self, module_dir):
        sys.path.insert(0, module_dir)
        import frlq  # noqa: E402  (the built module; only for the truth model's matrices)
        directory = os.path.join(ROOT, "problems", self.name)
        self.problem = frlq.load_problem(directory)
        self._nominal = dict(self.problem.nominal_parameters)
        # The draws are centred on the identified values the canonical configs use (the
        # amplifier gain is 16.8 there, 1 in Table 1), where the tuned design meets the spec.
        calibrated = os.path.join(ROOT, "results", "identify_iibm", "calibrated_parameters.yaml")
        self._centre = dict(frlq.load_problem(directory, calibrated).nominal_parameters)

    def nominal(self):
        return dict(self._nominal)

    def draw_parameters(self, rng):
        p = dict(self._centre)
        for name, value in p.items():
            if name not in self.FIXED and value > 0:
                p[name] = value * rng.uniform(0.7, 1.3)
        p["carriage_offset_m"] = rng.uniform(-0.25, 0.25)
        return p

    def plant(self, parameters):
        ss = self.problem.truth_model(parameters)
        names = list(ss.output_names)
        rows = [names.index("carriage_position_m"), names.index("carriage_velocity_m_s")]
        C = np.asarray(ss.C)[rows]
        assert not np.any(np.asarray(ss.D)[rows]), "the oracle assumes no feedthrough"
        return np.asarray(ss.A), np.asarray(ss.B)[:, :1], C

    def draw_designs(self, rng):
        # Half the draws near the tuned first-order design (alpha 0.004 s, beta/alpha 23,
        # q 742: results/tune_iibm_frlq), which sits on the spec's limits, so that spec_met
        # claims and verdicts near a limit are checked too; the others anywhere.
        if rng.uniform() < 0.5:
            alpha = 0.004 * rng.uniform(0.8, 1.25)
            frlq_weights = dict(alpha_s=alpha, beta_s=alpha * 23.0 * rng.uniform(0.8, 1.25),
                                q=742.0 * rng.uniform(0.8, 1.25))
        else:
            frlq_weights = log_uniform_weights(rng, (0.002, 0.05), (1e2, 1e5))
        pd = dict(kp_per_m=rng.uniform(10.0, 300.0), kd_per_m_s=rng.uniform(0.5, 20.0))
        return frlq_weights, pd


def run_frlq(frlq, work, case, index, p, frlq_weights, pd, rate):
    folder = os.path.join(work, "draw%02d" % index)
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    with open(os.path.join(folder, "parameters.yaml"), "w") as f:
        f.write("parameters:\n" + "".join("  %s: %.17g\n" % kv for kv in p.items()))
    config = os.path.join(folder, "evaluate.yaml")
    with open(config, "w") as f:
        f.write("description: independent check draw %d\n" % index)
        f.write("output_directory: %s\n" % os.path.join(folder, "out"))
        f.write("problem: %s\nparameters_file: %s\n" %
                (os.path.join(ROOT, "problems", case.name), os.path.join(folder, "parameters.yaml")))
        f.write("design_model: %s\n" % case.design_model)
        f.write("evaluation: {servo_rate_hz: %d, discretization: zoh, horizon_s: %g}\n" %
                (rate, HORIZON_S))
        f.write("pd:\n  gains: {kp_per_m: %.17g, kd_per_m_s: %.17g}\n" %
                (pd["kp_per_m"], pd["kd_per_m_s"]))
        f.write("designs:\n  - {name: frlq, alpha_s: %.17g, beta_s: %.17g, r: 1.0, q: %.17g}\n" %
                (frlq_weights["alpha_s"], frlq_weights["beta_s"], frlq_weights["q"]))
    run = subprocess.run([frlq, "evaluate", config, "--quiet"], capture_output=True, text=True)
    if run.returncode not in (0, 1):
        return None, "frlq evaluate exit %d: %s" % (run.returncode, run.stderr[-400:])
    return os.path.join(folder, "out"), None


def check_draw(out, case, p, rate, label):
    failures = []
    result = json.load(open(os.path.join(out, "result.json")))
    controllers = {c["design"]: c for c in json.load(open(os.path.join(out, "controller.json")))}
    rows = list(csv.DictReader(open(os.path.join(out, "step_responses.csv"))))
    counts = {"stable": 0, "unstable": 0, "spec_met": 0}
    # `truth` is the problem's model at its nominal parameters, `truth_calibrated` the same model
    # with the draw's parameter file.
    for model, params in (("truth", case.nominal()), ("truth_calibrated", p)):
        if model not in result["models"]:
            failures.append("%s: no model %s in result.json" % (label, model))
            continue
        plant = case.plant(params)
        for design, entry in result["models"][model]["designs"].items():
            failures += check_design(entry["evaluation"], "%s %s %s" % (label, model, design),
                                     "%s_%s" % (model, design), controllers[design], plant,
                                     rate, rows, counts, SPECS[case.name])
    return failures, counts


def check_design(ev, where, column_stem, controllers_entry, plant, rate, rows, counts, spec):
    """Checks one design on one truth model; appends to counts; returns the failures."""
    failures = []
    travel, band = spec["travel"], spec["band"]
    controller = controllers_entry["sampled" if rate > 0 else "continuous"]
    t, y, u, stable, spectral, bound = simulate(plant, controller, rate, travel)
    tolerance = max(TOL_POLE, POLE_BOUND_FACTOR * bound)
    boundary = 1.0 if rate > 0 else 0.0
    if stable != (ev["stability"] != "unstable") and abs(spectral - boundary) > tolerance:
        failures.append("%s: frlq says %s, independent spectral value %.12g" %
                        (where, ev["stability"], spectral))
        return failures
    if abs(ev["spectral_abscissa"] - spectral) > tolerance:
        failures.append("%s: spectral value %.12g, independent %.12g (tolerance %.2g)" %
                        (where, ev["spectral_abscissa"], spectral, tolerance))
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
        dy = np.max(abs(csv_y - y_i)) / travel
        du = np.max(abs(csv_u - u_i)) / max(np.max(abs(u)), 1e-12)
        if dy > TOL_TRAJECTORY or du > TOL_TRAJECTORY:
            failures.append("%s: trajectory differs: position %.2e, command %.2e (relative)" %
                            (where, dy, du))
    else:
        failures.append("%s: no column %s in step_responses.csv" % (where, column))
    step = ev["step"]
    overshoot = max(0.0, np.max(y) / travel - 1.0)
    peak_u = np.max(abs(u))
    if abs(step["overshoot_fraction"] - overshoot) > TOL_METRIC:
        failures.append("%s: overshoot %.9g, independent %.9g" %
                        (where, step["overshoot_fraction"], overshoot))
    if abs(step["peak_command_v"] - peak_u) > TOL_METRIC * peak_u:
        failures.append("%s: peak command %.9g, independent %.9g" %
                        (where, step["peak_command_v"], peak_u))
    outside = np.nonzero(abs(y - travel) > band)[0]
    settled = outside.size == 0 or outside[-1] < len(y) - 1
    ts = step.get("settling_time_absolute_s")
    if settled and outside.size:
        last = t[outside[-1]]
        step_s = t[1] - t[0]
        if ts is None or not (last - 1e-12 <= ts <= last + step_s + 1e-12):
            failures.append("%s: settling time %s, independent: last sample outside the band "
                            "at %.6f s" % (where, ts, last))
    sse = abs(y[-1] - travel)
    independent = {
        "overshoot_ok": overshoot <= spec["overshoot"],
        "command_limit_ok": peak_u <= spec["command"],
        "settled_in_time": settled and (outside.size == 0 or t[outside[-1]] < spec["settling"]),
        "steady_state_ok": sse <= spec["sse"],
    }
    check = ev["spec_check"]
    for key, value in independent.items():
        # Skip verdicts within rounding of their limit (the two sides may round differently).
        near = {"overshoot_ok": abs(overshoot - spec["overshoot"]) < 1e-9,
                "command_limit_ok": abs(peak_u - spec["command"]) < 1e-9 * spec["command"],
                "settled_in_time": outside.size and abs(t[outside[-1]] - spec["settling"]) <= t[1] - t[0],
                "steady_state_ok": abs(sse - spec["sse"]) < 1e-12}[key]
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
    parser.add_argument("--problem", choices=sorted(SPECS), default="two_mass_belt")
    parser.add_argument("--python-module-dir", help="build/python (for --problem iibm_axis1)")
    args = parser.parse_args()
    if args.problem == "two_mass_belt":
        case = TwoMassBelt()
    elif not args.python_module_dir:
        parser.error("--problem %s needs --python-module-dir" % args.problem)
    else:
        case = IibmAxis(args.python_module_dir)
    rng = np.random.default_rng(args.seed)
    os.makedirs(args.work_dir, exist_ok=True)
    failures, totals = [], {"stable": 0, "unstable": 0, "spec_met": 0}
    for index in range(args.draws):
        p = case.draw_parameters(rng)
        frlq_weights, pd = case.draw_designs(rng)
        rate = [1000, 2000][index // 2 % 2] if index % 2 == 0 else 0
        label = "draw %d (%s)" % (index, "%d Hz" % rate if rate else "continuous")
        out, error = run_frlq(args.frlq, args.work_dir, case, index, p, frlq_weights, pd, rate)
        if error:
            failures.append("%s: %s" % (label, error))
            continue
        found, counts = check_draw(out, case, p, rate, label)
        failures += found
        for key in totals:
            totals[key] += counts[key]
    print("independent evaluation check (%s): %d draws, %d stable and %d unstable truth loops, %d "
          "spec_met claims; %d failures" % (case.name, args.draws, totals["stable"], totals["unstable"],
                                            totals["spec_met"], len(failures)))
    for f in failures:
        print("  FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
