# Spec-driven tuning of the paper's first-order FRLQ weight on the IIBM axis (issue 4).
# Minimize the steady-state response to the 36 rad/s sinusoid added to the position feedback
# (the paper's Fig. 10 test) subject to the step spec, on the calibrated 13th-order model at
# three carriage positions along the stroke (the belt stiffness changes with position); the
# design is judged on the worst of them.
description: tuned first-order FRLQ (NLopt SLSQP, exact gradients)
output_directory: results/tune_iibm_frlq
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
# The sampled constraints as maxima over 0.1 s windows (222 rows instead of 19,527, the same
# feasible set; the design is verified on every sample): COBYLA's own linear algebra over the
# rows was most of the run (measured 2026-12-18: 1.75 s -> 0.46 s, both starts converged).
constraints:
  constraint_window_s: 0.1
optimizer:
  backend: nlopt
  seed: 1
  num_starts: 2
  # A start that does not end converged and feasible is reported as it ended and replaced by
  # another (the next random point), at most 8 times, until 2 starts have converged feasible.
  # A failed SLSQP start costs 10-40 evaluations (0.05-0.15 s on the robust set); with 4, one
  # seed (4) of the robust config used them all after the margin refinement of 0a45d20 changed
  # the rounding (5 of 6 starts infeasible; 2026-12-18).
  replacement_starts: 8
  max_evaluations: 6000
  nlopt:
    # SLSQP with the exact gradients from the initial point and random points, no global stage.
    # Why not ISRES (100 evaluations a start) + COBYLA, used until 2026-12-18: over optimizer
    # seeds 1-10, COBYLA ended 3 starts at a local minimum of the constraint violation
    # (0.078-0.081), running to its 3,000-evaluation budget, and with seed 9 the run stopped on
    # the 6,000 budget at 0.0246 m, 94 % above the optimum (0.12-1.0 s). SLSQP from random
    # starts: 2 of 42 starts over seeds 1-20 ended infeasible, each replaced; every one of
    # seeds 1-20 ended with 2 converged starts at the same optimum (within 3.3e-7 of each
    # other), in 0.06-0.16 s of optimizer, one core (measured 2026-12-18). No configured NLopt
    # run is derivative-free now: COBYLA stays available (local_algorithm: COBYLA) for designs
    # without exact gradients.
    global_algorithm: none
    local_algorithm: SLSQP
    # A guard, not the stop: SLSQP converges in 10-40 evaluations (polishing restart included).
    local_max_evaluations: 1000
# Nonlinear verification of the design(s) (docs/config_reference.md, `nonlinear`): the step with
# the spec's command limit as saturation, an ASSUMED 20 N Coulomb friction in the carriage's
# linear bearing (the paper gives none) and the spec's encoder quantization; clamping
# anti-windup on the weight states (`frlq export` carries the same choice).
nonlinear:
  command_limit: spec
  coulomb_friction_n: 20
  friction_between: [carriage, beam3]
  friction_smoothing_m_s: 1.0e-3
  counts_per_metre: spec
  velocity: plant_output
  anti_windup: clamping
  substeps: 10
