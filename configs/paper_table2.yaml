# Reproduction of Lee & Rutherford (1999), Table 2 / Figs. 8, 10, 11: `frlq evaluate configs/paper_table2.yaml`
problem: problems/iibm_axis1
parameter_overrides: results/identify_iibm/calibrated_parameters.yaml   # calibrated truth (frlq identify); the raw Table 1 model is evaluated too
design_model: rounded              # A = [0 1; 0 -25], B = [0; 9] (Section 4)
output: results/paper_reproduction
feedback:
  position: carriage_position_m
  velocity: carriage_velocity_m_s
  performance: carriage_position_m
controller:
  implementation: sampled_data     # PMAC servo loop; `continuous` = the paper's SIMULINK model
  servo_rate_hz: 1000
  discretization: zoh
simulation:
  horizon_s: 1.5
disturbances:
  frequency_rad_s: 36              # the structure resonance (Fig. 6)
  position_amplitude_counts: 10000 # Fig. 10: added to the position feedback
  forward_amplitude_counts: 10000  # Fig. 11: added to the command, via the PD's Kp (see NOTE.md)
margins:
  omega_min_rad_s: 0.01
  omega_max_rad_s: 100000
  num_points: 3000
pd:                                # the paper's "well-tuned PD" gains are not printed: grid search
  kp: {min: 5, max: 2000, count: 60}
  kd: {min: 0.05, max: 100, count: 60}
  target_settling_s: 0.4
  max_overshoot: 0.001
designs:
  - {name: paper_table2, alpha: 0.02, beta: 0.2, r: 1.0, q: 1000}
