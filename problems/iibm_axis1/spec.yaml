# Performance specification of the IIBM axis 1 (Lee & Rutherford 1999, Section 2): the one source
# of truth for "meets the spec" in every frlq command (evaluate, tune, run, batch). Tune configs
# may only tighten these limits, and their results say when they did.
description: >
  Travel 22 in (0.5588 m) in at most 0.5 s with at most 5 % overshoot and a steady-state error of
  at most 1/8 in (the paper prints "1/8th in (31.7 mm)"; 1/8 in = 3.175 mm).
travel_m: 0.5588                    # 22 in
settling_time_s: 0.5
settling_band_m: 3.175e-3           # 1/8 in
overshoot_fraction_max: 0.05
steady_state_error_max_m: 3.175e-3  # 1/8 in
# ASSUMPTION (documented in README.md, "Decisions"): the paper states no voltage limit. The
# command is bounded by the PMAC's +/-10 V DAC range, so |u| <= 10 V is part of the spec; the
# tune configs used 10 V before this was written here.
command_limit_v: 10.0
# ASSUMPTION: the paper states no margin requirement; 30 deg / 6 dB at the plant input are the
# usual robustness minima, and the tune configs required them before this was written here.
phase_margin_deg_min: 30.0
gain_margin_db_min: 6.0
counts_per_metre: 35790.98067287044      # 20000 encoder counts ~ 22 in = 0.5588 m (Section 5)
signals:
  position_output: carriage_position_m   # the encoder on the carriage
  velocity_output: carriage_velocity_m_s
  performance_output: carriage_position_m
  command_input: command
disturbances:
  # Fig. 10: a 10,000-count sinusoid at the 36 rad/s structure resonance (Fig. 6) added to the
  # position feedback.
  feedback:
    signal: sinusoid
    injection: position_measurement
    frequency_rad_s: 36.0
    amplitude: 10000.0
    units: counts
  # Fig. 11: the same sinusoid added to the command. The paper gives its amplitude in encoder
  # counts (PMAC units); the loop is linear, so every comparison is a ratio between controllers
  # at the same amplitude, and one command unit (1 V) is used.
  forward:
    signal: sinusoid
    injection: command
    frequency_rad_s: 36.0
    amplitude: 1.0
    units: command
