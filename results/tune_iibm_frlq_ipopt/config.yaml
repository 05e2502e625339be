# Spec-driven tuning of the paper's first-order FRLQ weight on the IIBM axis (issue 4).
# Minimize the steady-state response to the 36 rad/s sinusoid added to the position feedback
# (the paper's Fig. 10 test) subject to the step spec, on the calibrated 13th-order model at
# three carriage positions along the stroke (the belt stiffness changes with position); the
# design is judged on the worst of them.
description: tuned first-order FRLQ (Ipopt, sampled-response constraints, exact gradients)
output_directory: results/tune_iibm_frlq_ipopt
problem: problems/iibm_axis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml
design_model: rounded
design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
    r: {value: 1.0}   # only q/r^2 matters for the gain: r stays fixed
models:
  sweep:
    carriage_offset_m: [-0.2794, 0.0, 0.2794]   # ends and centre of the 0.5588 m travel
evaluation:
  horizon_s: 1.5
  servo_rate_hz: 1000       # sampled-data controller (PMAC servo interrupt), ZOH plant
  discretization: zoh
objective: feedback_disturbance
# Limits: problems/iibm_axis1/spec.yaml (settling, band, overshoot, error, the 10 V command
# limit and the 30 deg / 6 dB margin minima); a number here may only tighten one.
formulation: sampled        # y(t_k) <= (1+os) x_ref; |y(t_k) - x_ref| <= band after 0.5 s; |u_k| <= limit
optimizer:
  backend: ipopt
  seed: 1
  num_starts: 3
  max_evaluations: 20000
  ipopt:
    tol: 1.0e-6
    acceptable_tol: 1.0e-4
    max_iter: 200
