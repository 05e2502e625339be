# Performance specification of the two-mass belt axis example (stated as an example; README.md).
description: >
  Move the carriage 0.3 m in at most 0.8 s into a +/- 1 mm band with at most 5 % overshoot and
  a steady-state error of at most 1 mm, within the amplifier's +/- 10 V command range, with
  30 deg / 6 dB margins at the plant input.
travel_m: 0.3
settling_time_s: 0.8
settling_band_m: 1.0e-3
overshoot_fraction_max: 0.05
steady_state_error_max_m: 1.0e-3
command_limit_v: 10.0               # the servo amplifier's +/- 10 V input range
phase_margin_deg_min: 30.0
gain_margin_db_min: 6.0
counts_per_metre: 200000.0          # linear scale with 5 um resolution
signals:
  position_output: carriage_position_m   # the linear scale on the carriage
  velocity_output: carriage_velocity_m_s
  performance_output: carriage_position_m
  command_input: command
disturbances:
  # Vibration of the scale's mounting: 1000 counts (5 mm) at 60 rad/s added to the position
  # measurement.
  feedback:
    signal: sinusoid
    injection: position_measurement
    frequency_rad_s: 60.0
    amplitude: 1000.0
    units: counts
  # A cogging/ripple torque: 0.5 V equivalent at 60 rad/s added to the command.
  forward:
    signal: sinusoid
    injection: command
    frequency_rad_s: 60.0
    amplitude: 0.5
    units: command
