# FRF of the IIBM axis from the simulated closed-loop log of configs/excite_iibm_closed_loop.yaml
# (issue 14): exact per-period averaging of the multisine (first period discarded as transient);
# with the loop closed, mean(Y)/mean(U) over periods is the indirect estimate T_ry / T_ru, which
# the fed-back encoder quantization does not bias. Output: results/frf_iibm_closed_loop/frf.csv,
# read by configs/identify_iibm_from_frf.yaml.
output_directory: results/frf_iibm_closed_loop
logs: [results/excite_iibm_closed_loop/log.csv]
columns:
  time: time_s
  reference: excitation
  input: command
  output: motor_position_m
method: periodic
periodic:
  excitation_description: results/excite_iibm_closed_loop/excitation.json
  transient_periods: 1
confidence_level: 0.95
hold_correction: zoh      # the log is sampled behind the card's DAC; identify fits G(i w)
