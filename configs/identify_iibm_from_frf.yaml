# Identify the IIBM axis from the FRF that frlq frf estimated from a simulated closed-loop log
# (configs/excite_iibm_closed_loop.yaml -> configs/frf_iibm_closed_loop.yaml; issue 14). The
# log was simulated with problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml, so the
# fit can be checked against those values (scripts/frf_example_iibm_closed_loop.sh does). The
# data carry per-point weights 1/sd(ln|H|) from the period-to-period spread (column `weight`).
# The band ends at 50 Hz (fs/20, where the hold correction is exact to ~1e-4), below the belt
# and structure resonances' influence, so K_belt and K_b stay at their model values.
output_directory: results/identify_iibm_from_frf
problem: problems/iibm_axis1
measured_output: motor_position_m
data:
  file: results/frf_iibm_closed_loop/frf.csv
free_parameters:
  amplifier_gain: {initial: 10.0, lower: 0.1, upper: 1000.0}
  b_m: {lower: 7.12e-4, upper: 0.3}
  b_f: {lower: 0.1, upper: 1000.0}
  L_a: {lower: 1.0e-4, upper: 0.1}
fit:
  residual: log_magnitude_phase
  starts: 1
  seed: 7
calibration:
  unidentifiable: initial
