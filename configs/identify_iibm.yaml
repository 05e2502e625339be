# Calibrate the 13th-order IIBM model (problems/iibm_axis1/model.yaml) against the paper's
# measured transfer function eq. (1), G(s) = 9.1095/(s(s+25.133)), over the measured band
# 0.1-6 Hz. The data file is DERIVED from eq. (1) (the raw analyzer data are not available).
#
# Why these free parameters (see problems/iibm_axis1/data/README.md):
#  - amplifier_gain: the input of eq. (1) is not the model's armature volt (units of eq. (1) are
#    not stated); the raw Table 1 model has x/u ~ 0.5425/(s(s+19.3)), so a gain ~16.8 reconciles
#    the high-frequency asymptote K/s^2;
#  - b_m (motor friction) moves the mechanical pole from ~19.3 to 25.133 rad/s;
#  - L_a: eq. (1) shows no electrical lag up to 6 Hz, the Table 1 inductance (L_a/R_a = 8.3 ms)
#    would give ~17 deg at 6 Hz;
#  - b_f: the bearing friction couples the carriage to the lightly damped structure modes
#    (14, 27, 34 rad/s in model.yaml); eq. (1) shows none, so the coupling must be weaker;
#  - K_belt: free to show that the data (below the ~265 Hz belt resonance) cannot determine it.
# Output: the PMAC's motor encoder (motor_position_m, carriage-equivalent metres).
output_directory: results/identify_iibm
problem: problems/iibm_axis1
measured_output: motor_position_m
data:
  file: problems/iibm_axis1/data/eq1_analyzer_0p1_6hz.csv
  frequency_column: frequency_hz
  frequency_unit: hz
  magnitude_column: magnitude_db
  magnitude_unit: db
  phase_column: phase_deg
  phase_unit: deg
free_parameters:
  amplifier_gain: {initial: 10.0, lower: 0.1, upper: 1000.0, scale: log}
  b_m: {lower: 7.12e-4, upper: 0.3, scale: log}
  b_f: {lower: 0.1, upper: 1000.0, scale: log}
  L_a: {lower: 1.0e-5, upper: 0.03, scale: log}
  K_belt: {lower: 1.0e6, upper: 1.0e9, scale: log}
fit:
  residual: log_magnitude_phase
  loss: none
  starts: 1
  seed: 1
  # The data are noise-free (derived from eq. (1), itself a 2nd-order fit to analyzer data whose
  # noise is not published), so the noise level cannot be estimated from the residuals: declare
  # an analyzer's repeatability, 1 % (0.087 dB, 0.57 deg), against which the model must explain
  # the data. The prior acts only along the directions the data leave undetermined (K_belt),
  # keeping them at their Table 1 values.
  noise_level: 0.01
  prior_weight: 0.01
  minimum_rms_sensitivity: 1.0e-3
calibration:
  unidentifiable: initial
