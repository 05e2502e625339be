# Spec-driven tuning of the first-order FRLQ weight on the two-mass belt axis: minimize the
# steady-state response to the problem's feedback disturbance (problems/two_mass_belt/spec.yaml)
# subject to its step spec, on the identified model at both ends and the middle of the stroke
# (the belt spans, hence the belt stiffness, change with the carriage position). Small budgets:
# this config is also the CI job of the second problem.
description: tuned first-order FRLQ on the two-mass belt axis (NLopt ISRES + COBYLA)
output_directory: results/tune_two_mass_belt_frlq
problem: problems/two_mass_belt
parameters_file: results/identify_two_mass_belt/calibrated_parameters.yaml
design_model: rigid
design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
    r: {value: 1.0}   # only q/r^2 matters for the gain: r stays fixed
models:
  sweep:
    position_offset_m: [-0.15, 0.0, 0.15]   # ends and centre of the 0.3 m travel
evaluation:
  horizon_s: 1.6
  servo_rate_hz: 2000       # sampled-data controller, ZOH plant
  discretization: zoh
objective: feedback_disturbance
# Limits: problems/two_mass_belt/spec.yaml; a number here may only tighten one.
optimizer:
  backend: nlopt
  seed: 1
  num_starts: 1
  # A guard, not the stop: COBYLA converges (NLOPT_FTOL_REACHED, confirmed by its polishing
  # restarts) after 1038 evaluations (measured 2026-12-18); at the old 900 the run stopped on
  # the budget, which is now reported as not_converged (exit 1), as it should be.
  max_evaluations: 3000
  nlopt:
    global_algorithm: ISRES
    local_algorithm: COBYLA
    global_max_evaluations: 400
    # A guard too: under clang's sanitizer build COBYLA's path rounds differently and 400 ran
    # out before its tolerance test (not_converged); GCC's converges within the first 400.
    local_max_evaluations: 2000
