# The PD baseline u = Kp (x_ref - x) - Kd v, tuned by the same objective and constraints as the
# FRLQ runs, so that the comparison is like for like.
description: tuned PD baseline (NLopt ISRES + COBYLA)
output_directory: results/tune_iibm_pd
problem: problems/iibm_axis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml
design_model: rounded
design:
  controller: pd
  variables:
    kp_per_m: {initial: 30.0, lower: 1.0, upper: 2000.0, scale: log}
    kd_per_m_s: {initial: 1.0, lower: 0.01, upper: 100.0, scale: log}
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
optimizer:
  backend: nlopt
  seed: 1
  num_starts: 2
  max_evaluations: 4000
  nlopt:
    global_algorithm: ISRES
    local_algorithm: COBYLA
    global_max_evaluations: 1000
    local_max_evaluations: 800
