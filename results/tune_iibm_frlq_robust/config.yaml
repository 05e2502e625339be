# Robust variant of tune_iibm_frlq.yaml (issue 10 item 6): the truth models are also drawn from
# the identification's covariance (results/identify_iibm/fit.json, in the fit's parameter space),
# and the tuned design is judged afterwards on 200 independent draws (the spec yield).
# Spec-driven tuning of the paper's first-order FRLQ weight on the IIBM axis (issue 4).
# Minimize the steady-state response to the 36 rad/s sinusoid added to the position feedback
# (the paper's Fig. 10 test) subject to the step spec, on the calibrated 13th-order model at
# three carriage positions along the stroke (the belt stiffness changes with position); the
# design is judged on the worst of them.
description: tuned first-order FRLQ over the identified uncertainty (NLopt SLSQP, exact gradients)
output_directory: results/tune_iibm_frlq_robust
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
  # Each draw at every carriage position; parameters the data did not determine (b_f, L_a,
  # K_belt for eq. (1)'s band) keep the calibrated values and are listed in the result.
  from_identification: {file: results/identify_iibm/fit.json, samples: 2, seed: 1,
                        validation_samples: 200}
evaluation:
  horizon_s: 1.5
  servo_rate_hz: 1000       # sampled-data controller (PMAC servo interrupt), ZOH plant
  discretization: zoh
objective: feedback_disturbance
# Limits: problems/iibm_axis1/spec.yaml (settling, band, overshoot, error, the 10 V command
# limit and the 30 deg / 6 dB margin minima); a number here may only tighten one.
# Nine truth models give 58,581 per-sample rows; as maxima over 0.1 s windows (666 rows, the same
# feasible set) the optimizers' own linear algebra over them is small (issue 10 item 7).
# Settling back-off (issue 10 item 6): the band from the 0.5 s deadline on is tightened to 85 %
# of the spec's 3.175 mm. On the spec's band itself the tuned design sits where a lobe of the
# response touches the band edge at the deadline on the tuning models, and the smallest change
# of the plant pushes that lobe out: the settling time then jumps by a lobe (0.657 s worst), and
# the spec was met on only 43 of the 600 validation plants. Measured 2026-12-18 on these 600
# (200 draws x 3 positions; the back-off was chosen on them): band 90 % -> 594/600 (worst
# settling 0.5003 s), 85 % -> 600/600 (worst 0.4988 s; with seed 2, i.e. other tuning and
# validation draws, 600/600 too), for a feedback-disturbance response 6 % above the
# unbacked-off optimum (0.013485 m against 0.012715 m). A deadline back-off (settling_time_s
# 0.45 s) is the weaker remedy: 352/600 at +26 %.
constraints:
  constraint_window_s: 0.1
  settling_band_m: 2.69875e-3   # 0.85 x the spec's 3.175e-3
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
    # Why not ISRES + COBYLA (the first-order config's): on this backed-off problem COBYLA has a
    # local minimum of the constraint violation (0.092: the command limit, beta/alpha at its
    # upper bound), and ISRES's least-violating point often lies in its basin: over optimizer
    # seeds 1-10 with 300 ISRES evaluations a start, 5 of 20 starts ended there, seed 9 both
    # (the run infeasible), and such a start often runs COBYLA to its 3,000-evaluation budget
    # (over seeds 1-20: 10 of 40 starts; runs 0.96-3.0 s with one, 0.68-1.1 s without). SLSQP
    # from random starts: 10 of 50 starts over seeds 1-20 ended infeasible (seed 4: 6), each
    # within 10-40 evaluations; with the replacement starts every one of seeds 1-20 ended with
    # 2 converged starts at the same optimum (within 2.2e-7 of Ipopt's), in 0.18-0.48 s of
    # optimizer, 1.0 s for seed 4, one core (measured 2026-12-18 at 0a45d20 + this change;
    # tests/tune/backend_agreement_test.cc). ISRES
    # (100 evaluations) before SLSQP did not help: 5 of 20 starts infeasible over seeds 1-10.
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
