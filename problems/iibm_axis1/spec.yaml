# Performance specification of the IIBM axis 1 (Lee & Rutherford 1999, Section 2).
description: >
  Travel 22 in (0.5588 m) in at most 0.5 s with at most 5 % overshoot and a steady-state error of
  at most 1/8 in (the paper prints "1/8th in (31.7 mm)"; 1/8 in = 3.175 mm).
travel_m: 0.5588                    # 22 in
settling_time_s: 0.5
settling_band_m: 3.175e-3           # 1/8 in
overshoot_fraction_max: 0.05
steady_state_error_max_m: 3.175e-3  # 1/8 in
command_limit_v: null               # the paper states no voltage limit
counts_per_metre: 35790.98067287044      # 20000 encoder counts ~ 22 in = 0.5588 m (Section 5)
