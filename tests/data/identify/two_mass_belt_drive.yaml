# Test model (second model family of the identification property test, tests/identify/
# frequency_fit_property_test.cc): a torque-driven two-mass belt drive. A motor pulley (inertia
# J_m, radius r) drives a load carriage (mass M_L) through an elastic belt (k_belt, light internal
# damping c_belt); bearing frictions b_m (motor) and b_L (load guide). Input: motor torque
# (force_input, N*m); output: motor velocity (rad/s), as a tachometer would measure it.
# Values chosen for the test (not a real machine): reflected load inertia M_L r^2 = J_m, belt
# antiresonance sqrt(k_belt / M_L) = 2000 rad/s (318 Hz), resonance 2828 rad/s (450 Hz), belt
# damping ratio ~3.5e-4 (a lightly damped mode, like the IIBM structure).
name: two_mass_belt_drive
description: torque-driven motor pulley and load carriage on an elastic belt (identification test model)
parameters:
  J_m: {value: 2.0e-3, unit: kg*m^2, description: "motor and pulley inertia"}
  r: {value: 0.02, unit: m, description: "pulley radius"}
  M_L: {value: 5.0, unit: kg, description: "load carriage mass"}
  k_belt: {value: 2.0e7, unit: N/m, description: "belt stiffness"}
  c_belt: {value: 5.0, unit: N*s/m, description: "belt internal damping (light)"}
  b_m: {value: 1.0e-3, unit: N*m*s/rad, description: "motor bearing friction"}
  b_L: {value: 2.0, unit: N*s/m, description: "load guide friction"}
coordinates:
  - {name: motor, kind: rotational, inertia: J_m}
  - {name: load, kind: translational, mass: M_L}
springs:
  - {name: belt, between: [load, motor], ratios: [1, r], stiffness: k_belt}
dampers:
  - {name: belt_damping, between: [load, motor], ratios: [1, r], damping: c_belt}
  - {name: motor_bearing, between: [motor, ground], damping: b_m}
  - {name: load_guide, between: [load, ground], damping: b_L}
force_input: {coordinate: motor, ratio: 1}
outputs:
  - {name: motor_velocity_rad_s, quantity: velocity, coordinate: motor, unit: rad/s}
  - {name: load_velocity_m_s, quantity: velocity, coordinate: load, unit: m/s}
