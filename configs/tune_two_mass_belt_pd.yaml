# The PD baseline u = Kp (x_ref - x) - Kd v on the two-mass belt axis, tuned by the same
# objective and spec as the FRLQ run (like for like). Small budgets (CI job).
description: tuned PD baseline on the two-mass belt axis (NLopt ISRES + COBYLA)
output_directory: results/tune_two_mass_belt_pd
problem: problems/two_mass_belt
parameters_file: results/identify_two_mass_belt/calibrated_parameters.yaml
design_model: rigid
design:
  controller: pd
  variables:
    kp_per_m: {initial: 20.0, lower: 1.0, upper: 2000.0, scale: log}
    kd_per_m_s: {initial: 2.0, lower: 0.01, upper: 100.0, scale: log}
models:
  sweep:
    position_offset_m: [-0.15, 0.0, 0.15]
evaluation:
  horizon_s: 1.6
  servo_rate_hz: 2000
  discretization: zoh
objective: feedback_disturbance
# Limits: problems/two_mass_belt/spec.yaml; a number here may only tighten one.
optimizer:
  backend: nlopt
  seed: 1
  num_starts: 1
  max_evaluations: 600
  nlopt:
    global_algorithm: ISRES
    local_algorithm: COBYLA
    global_max_evaluations: 300
    local_max_evaluations: 300
