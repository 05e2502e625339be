# The PD baseline u = Kp (x_ref - x) - Kd v, tuned by the same objective and constraints as the
# FRLQ runs, so that the comparison is like for like.
description: tuned PD baseline (NLopt ISRES + COBYLA)
output_directory: results/tune_iibm_pd
problem: problems/iibm_axis1
parameters: results/identify_iibm/calibrated_parameters.yaml
design_model: rounded
design:
  controller: pd
  variables:
    kp_per_m: {initial: 30.0, lower: 1.0, upper: 2000.0, scale: log}
    kd_per_m_s: {initial: 1.0, lower: 0.01, upper: 100.0, scale: log}
models:
  carriage_offsets_m: [-0.2794, 0.0, 0.2794]
evaluation:
  horizon_s: 1.5
  servo_rate_hz: 1000
  discretization: zoh
objective: feedback_disturbance
constraints:
  settling_time_s: spec
  overshoot_fraction_max: spec
  steady_state_error_max_m: spec
  command_limit_v: 10.0
  phase_margin_deg_min: 30.0
  gain_margin_db_min: 6.0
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
