# The same closed-loop log as configs/frf_iibm_closed_loop.yaml, by Welch averaging with the
# indirect estimator T_ry / T_ru (what one would use for a non-periodic excitation such as noise
# or a chirp). One segment per period and a rectangular window make it leakage-free for this
# periodic multisine, so it must agree with the periodic estimate (issue 14).
output_directory: results/frf_iibm_closed_loop_welch
logs: [results/excite_iibm_closed_loop/log.csv]
sample_rate_hz: 1000
columns:
  reference: excitation
  input: command
  output: motor_position_m
method: welch
estimator: indirect
welch:
  segment_samples: 8192
  overlap_fraction: 0.0
  window: rectangular
  detrend: none
band_hz: [0.2, 50]
confidence_level: 0.95
hold_correction: zoh
