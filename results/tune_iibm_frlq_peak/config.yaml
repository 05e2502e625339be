# Higher-order FRLQ weight (the paper's future work): the paper's first-order section cascaded
# with a second-order peak section that makes command at the structure resonance (~36 rad/s)
# expensive, so the controller does not answer a 36 rad/s position-feedback disturbance.
description: tuned FRLQ with first-order + peak weight (Ipopt, exact gradients)
output_directory: results/tune_iibm_frlq_peak
problem: problems/iibm_axis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml
design_model: rounded
design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
    r: {value: 1.0}
  sections:
    - type: peak
      frequency_rad_s: {initial: 36.0, lower: 20.0, upper: 80.0, scale: log}
      gain: {initial: 3.0, lower: 1.1, upper: 100.0, scale: log}
      denominator_damping: {initial: 0.2, lower: 0.02, upper: 1.0, scale: log}
models:
  sweep:
    carriage_offset_m: [-0.2794, 0.0, 0.2794]
evaluation:
  horizon_s: 1.5
  servo_rate_hz: 1000
  discretization: zoh
objective: feedback_disturbance
# Limits: problems/iibm_axis1/spec.yaml (settling, band, overshoot, error, the 10 V command
# limit and the 30 deg / 6 dB margin minima); a number here may only tighten one.
# The sampled rows as maxima over 0.25 s windows (105 rows; the same feasible set as per sample):
# measured 2026-12-17 at load 4, 244 evaluations and 2.3-2.4 s in two runs against 372 and
# 3.8-4.0 s with the Ipopt default of 0.1 s (222 rows), the same optimum; the difference is
# mostly the starts' paths (1.8 s with 0.1 s windows on an earlier build of the same code).
constraints:
  constraint_window_s: 0.25
# Ipopt with exact gradients: on
# this six-variable design NLopt's COBYLA did not converge (measured 2026-12-17, issue 10 item
# 7: ISRES 2500 + COBYLA 1500 per start stopped on the 8000-evaluation budget after 7.5-10 s,
# its two starts 32 % apart; with ISRES 200, 3400-3700 evaluations, still budget stops), while
# Ipopt's starts all converge to one optimum (4 of 4 within 2e-7, about 0.6 s each).
optimizer:
  backend: ipopt
  seed: 1
  num_starts: 3
  max_evaluations: 20000
  ipopt:
    tol: 1.0e-6
    acceptable_tol: 1.0e-4
    max_iter: 200
