# Simulated closed-loop FRF experiment on the IIBM axis (issue 14): a log-spaced multisine with
# crest-factor-minimised phases, added to the output of the tuned PD (results/tune_iibm_pd:
# kp 18.76 V/m, kd 0.01 V/(m/s)), played at a 1 kHz servo rate for 1 transient + 5 periods.
# The "true" plant is the model with the parameters of the synthetic identification sweep
# (problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml), so that frlq identify on the
# estimated FRF can be checked against known values. Sensors: encoder quantization of one count
# (1/35790.98 m, spec counts_per_metre) on both positions with 1e-5 m of sensor noise (which
# also dithers the quantization: without it the rounding error repeats every period and looks
# like a nonlinear distortion), velocity noise 1e-4 m/s. The band stops at 50 Hz = fs/20, where
# the zero-order-hold correction of frlq frf is exact to ~1e-4 (frf/frf_estimate.h). The
# structure modes (damping ratio ~5e-4) would ring for minutes after a start at rest, so the
# simulation starts in the loop's periodic steady state (a real run waits for them).
# Chain: scripts/frf_example_iibm_closed_loop.sh (excite -> frf -> identify).
output_directory: results/excite_iibm_closed_loop
problem: problems/iibm_axis1
sample_rate_hz: 1000
periods: 6
amplitude_fraction: 0.3          # 3 V peak of the 10 V command limit
signal:
  kind: multisine
  period_samples: 8192           # 0.122 Hz resolution
  band_hz: [0.2, 50]
  grid: log
  points_per_decade: 25
  phases: minimized
  crest_iterations: 100
simulate:
  parameters_file: problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml
  loop: closed
  pd: {kp_per_m: 18.760438518514917, kd_per_m_s: 0.01000000132114857}
  logged_outputs: [carriage_position_m, carriage_velocity_m_s, motor_position_m]
  sensor_noise_sd: {carriage_position_m: 1.0e-5, carriage_velocity_m_s: 1.0e-4,
                    motor_position_m: 1.0e-5}
  quantization: {carriage_position_m: 2.794e-5, motor_position_m: 2.794e-5}
  initial_state: periodic_steady_state
  seed: 14
