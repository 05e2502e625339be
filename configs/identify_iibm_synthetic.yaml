# Recover known parameters of the 13th-order IIBM model from a synthetic wide-band sweep
# (0.1-500 Hz, 300 points, 2 % multiplicative complex noise, 4 outliers; made by
# scripts/make_identification_data.sh; truth in
# problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml). Starts from Table 1 values
# (gain 10). A Huber loss limits the outliers' pull; the points it leaves beyond 5 robust sd
# (fit.outlier_threshold) are then rejected and the fit repeated without the loss on the rest
# (fit.json `outliers`). The structure stiffness K_b is fitted too
# (truth: Table 1): its modes (damping ratio ~5e-4) are narrower than the point spacing, which
# gives a row of spurious minima; the default global stage (1-D scans + polishes, see
# src/identify/frequency_fit.h) finds the right one from a single start.
output_directory: results/identify_iibm_synthetic
problem: problems/iibm_axis1
measured_output: motor_position_m
data:
  file: problems/iibm_axis1/data/synthetic_sweep_0p1_500hz.csv
free_parameters:
  amplifier_gain: {initial: 10.0, lower: 0.1, upper: 1000.0}
  b_m: {lower: 7.12e-4, upper: 0.3}
  b_f: {lower: 0.1, upper: 1000.0}
  L_a: {lower: 1.0e-4, upper: 0.1}
  K_belt: {lower: 1.0e6, upper: 1.0e9}
  K_b: {lower: 1.0e3, upper: 1.0e6}
fit:
  residual: log_magnitude_phase
  loss: huber
  loss_scale: 0.05
  starts: 1
  seed: 7
calibration:
  unidentifiable: initial
