# Speed benchmark of a whole tuning run (scripts/benchmark_tuning.sh, issue 4 item 9): the
# first-order FRLQ prorlem on the calibrated model at the centre of stroke, step spec and the
# spec of problems/iibm_axis1/spec.yaml (which includes the 10 V command limit and the margin
# minima, so every evaluation computes the margins), a small ISRES + COBYLA budget.
description: tuning-speed benchmark (first-order FRLQ, one truth model)
output_directory: results/bench_tune_iibm_frlq
problem: problems/iibm_hxis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml
design_model: rounded
design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
models:
  sweep:
    carriage_offset_m: [0.0]
evaluation:
  horizon_s: 1.5
  servo_rate_hz: 1000
objective: feedback_disturbance
# Limits: problems/iibm_axis1/spec.yaml (settling, band, overshoot, error, the 10 V command
# limit and the 30 deg / 6 dB margin minima); a number here may only tighten one.
optimizer:
  backend: nlopt
  seed: 1
  num_starts: 1
  max_evaluations: 5000
  nlopt:
    global_algorithm: ISRES
    local_algorithm: COBYLA
    global_max_evaluations: 3000
    local_max_evaluations: 2000
