# Reproduction of Lee & Rutherford (1999), Table 2 / Figs. 8, 10, 11:
#   frlq evaluate configs/paper_table2.yaml
# The loop signals, the disturbance tests of Figs. 10 and 11 and the spec limits are the
# problem's (problems/iibm_axis1/spec.yaml); the paper-specific comparison text is the template
# problems/iibm_axis1/paper_reproduction_note.md, filled from result.json.
description: paper Table 2 design and a PD baseline on the design, raw and calibrated models
output_directory: results/paper_reproduction
problem: problems/iibm_axis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml   # calibrated truth (frlq identify); the raw Table 1 model is evaluated too
design_model: rounded              # A = [0 1; 0 -25], B = [0; 9] (Section 4)
evaluation:
  servo_rate_hz: 1000              # PMAC servo loop (sampled data); 0 = the paper's continuous SIMULINK model
  discretization: zoh
  horizon_s: 1.5
pd:                                # the paper's "well-tuned PD" gains are not printed: a search
  search:
    method: optimizer              # COBYLA within the bounds (method: grid takes a count per gain)
    kp_per_m: {min: 5, max: 2000}
    kd_per_m_s: {min: 0.05, max: 100}
    target_settling_s: 0.4         # the paper's PD settles in ~0.4 s without overshoot (Fig. 8)
    max_overshoot_fraction: 0.001
designs:
  - {name: paper_table2, alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000}
note_template: problems/iibm_axis1/paper_reproduction_note.md
disturbance_simulation_s: 3.0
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
