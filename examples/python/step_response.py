#!/usr/bin/python3
"""Step response of an FRLQ design, notebook style (also CTest `python_example_step_response`).

Run from the repository root after building (the module is in <build>/python):

    PYTHONPATH=build/python /usr/bin/python3 examples/python/step_response.py \
        --output step_response.png

1. load a problem folder, 2. look at the truth model at nominal and changed parameters,
3. synthesize an FRLQ design on the design model and check its Riccati solution,
4. evaluate it on the truth model (sampled-data controller, the problem's spec),
5. plot the step response and the command with matplotlib.
The script checks its own numbers (exit status 1 when a check fails), so it serves as a test.
"""
import argparse
import os
import sys

import numpy as np

import frlq

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--problem", default="problems/two_mass_belt")
parser.add_argument("--output", default="step_response.png", help="figure file (PNG)")
args = parser.parse_args()

# %% 1. The problem: truth model, design models, spec.
problem = frlq.load_problem(args.problem)
print(problem)
print("parameters:", ", ".join("%s=%g" % kv for kv in problem.nominal_parameters.items()))

# %% 2. The truth model as a state space (numpy arrays) and its frequency response.
plant = problem.truth_model()
omega = np.logspace(0, 4, 200)
response = plant.frequency_response(omega, output=0, input=0)
print("truth: %d states, outputs %s; |G| at %.0f rad/s = %.3g" %
      (plant.A.shape[0], plant.output_names, omega[100], abs(response[100])))

# %% 3. FRLQ synthesis: W(s) = r (beta s + 1)/(alpha s + 1), q on the position error.
weights = frlq.FrlqWeights(alpha_s=0.02, beta_s=0.2, r=1.0, q=1000.0)
design = frlq.synthesize_frlq(problem.design_model(), weights)
print("K =", np.array2string(design["K"], precision=4))
print("Riccati: relative residual %.1e, K error estimate %.1e, method %s" %
      (design["riccati"]["relative_residual"], design["riccati"]["gain_error_estimate"],
       design["riccati"]["method"]))

# %% 4. Evaluation on the truth model (the problem's servo rate, signals and spec).
evaluation = frlq.evaluate_frlq(problem, weights, horizon_s=1.5)
step = evaluation["step"]
print("status %s: overshoot %.1f %%, settling (relative band) %s s, steady-state error %.2e m" %
      (evaluation["status"], 100 * step["overshoot_fraction"], step["settling_time_relative_s"],
       step["steady_state_error_m"]))

# %% 5. Plot.
import matplotlib  # noqa: E402  (after the computation: the plot is the last step)

matplotlib.use("Agg" if os.environ.get("MPLBACKEND", "Agg") == "Agg" else
               os.environ["MPLBACKEND"])
import matplotlib.pyplot as plt  # noqa: E402

t, y, u = evaluation["time_s"], evaluation["position_m"], evaluation["command"]
fig, (ax_y, ax_u) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
ax_y.plot(t, y, label="position")
ax_y.axhline(step["target_m"], color="k", linestyle=":", label="target")
ax_y.set_ylabel("position (m)")
ax_y.legend()
ax_y.set_title("FRLQ step response on %s (alpha %.3g s, beta %.3g s)" %
               (os.path.basename(os.path.normpath(args.problem)), 0.02, 0.2))
ax_u.step(t, u, where="post")
ax_u.set_ylabel("command")
ax_u.set_xlabel("time (s)")
fig.tight_layout()
fig.savefig(args.output, dpi=100)
print("wrote", args.output)

# %% Checks (the example is a test): a stable design, a response that reaches the target's
# neighbourhood, the figure written, and numbers that agree with each other.
failures = []
if not np.all(design["closed_loop_poles"].real < 0):
    failures.append("design-model loop not stable")
if design["riccati"]["relative_residual"] > 1e-10:
    failures.append("Riccati residual %.1e" % design["riccati"]["relative_residual"])
if evaluation["status"] not in ("spec_met", "spec_not_met"):
    failures.append("evaluation status %s: %s" % (evaluation["status"], evaluation["message"]))
if not abs(y[-1] - step["target_m"]) <= 0.05 * abs(step["target_m"]):
    failures.append("final position %.4g far from target %.4g" % (y[-1], step["target_m"]))
if not (os.path.exists(args.output) and os.path.getsize(args.output) > 1000):
    failures.append("figure %s not written" % args.output)
for f in failures:
    print("CHECK FAILED:", f, file=sys.stderr)
sys.exit(1 if failures else 0)
