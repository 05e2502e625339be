# Two-mass belt-driven linear axis (a documented EXAMPLE, not a measured machine; README.md lists
# every value with its source or assumption). SI units throughout.
#  - motor rotor + drive pulley are one rotational coordinate (theta, rad);
#  - the carriage is one translational coordinate (x, m), on a linear guide with viscous friction;
#  - the closed belt loop is two elastic spans in parallel between the drive pulley surface
#    (r * theta) and the carriage, each k = EA / length; the idler pulley is light (massless);
#  - the command u (V) drives a current-controlled servo amplifier: torque = K_u * u (N*m), so
#    the input is a torque (force_input), no armature current state.
name: two_mass_belt
description: >
  Belt-driven linear axis: servo motor with a torque-mode amplifier turning a drive pulley, a
  steel-cord belt (two spans) pulling an 8 kg carriage on a linear guide.

parameters:
  J_m: {value: 3.0e-4, unit: kg*m^2, description: "motor rotor + drive pulley inertia (example)"}
  b_m: {value: 2.0e-4, unit: N*m*s/rad, description: "motor bearing viscous friction (example)"}
  r: {value: 0.02, unit: m, description: "drive pulley pitch radius"}
  K_u: {value: 1.0, unit: N*m/V, description: "torque per command volt (amplifier 2 A/V x K_t 0.5 N*m/A)"}
  m_c: {value: 8.0, unit: kg, description: "carriage + payload mass"}
  b_c: {value: 15.0, unit: N*s/m, description: "linear-guide viscous friction"}
  EA: {value: 6.0e4, unit: N, description: "belt axial rigidity (steel-cord belt, example)"}
  b_belt: {value: 16.0, unit: N*s/m, description: "belt internal damping (damping ratio ~0.02 of the belt mode)"}
  L_span: {value: 0.5, unit: m, description: "length of each belt span with the carriage at mid-stroke"}
  position_offset_m: {value: 0.0, unit: m, description: "carriage position relative to mid-stroke (lengthens span 1, shortens span 2); |offset| < L_span"}

coordinates:
  - name: motor
    symbol: theta
    kind: rotational
    inertia: J_m
    group: drive
    description: "motor shaft and drive pulley angle"
  - name: carriage
    symbol: x
    kind: translational
    mass: m_c
    group: load
    description: "carriage position against ground (the controlled variable)"

springs:
  # Stretch of a span: carriage displacement minus belt displacement at the pulley, x - r*theta.
  - name: belt_span1
    between: [carriage, motor]
    ratios: [1, r]
    axial_rigidity: EA
    length: "L_span + position_offset_m"
    description: "drive pulley to carriage"
  - name: belt_span2
    between: [carriage, motor]
    ratios: [1, r]
    axial_rigidity: EA
    length: "L_span - position_offset_m"
    description: "carriage to drive pulley around the (massless) idler"

dampers:
  - {name: motor_bearings, between: [motor, ground], damping: b_m}
  - {name: linear_guide, between: [carriage, ground], damping: b_c}
  - {name: belt_damping, between: [carriage, motor], ratios: [1, r], damping: b_belt}

force_input: {coordinate: motor, ratio: K_u, description: "torque-mode amplifier: torque = K_u * u"}

outputs:
  - {name: carriage_position_m, quantity: position, coordinate: carriage, unit: m,
     description: "carriage against ground (linear scale; the controlled variable)"}
  - {name: carriage_velocity_m_s, quantity: velocity, coordinate: carriage, unit: m/s}
  - {name: motor_position_m, quantity: position, coordinate: motor, scale: r, unit: m,
     description: "motor encoder in carriage-equivalent metres (r * theta)"}
  - {name: motor_velocity_m_s, quantity: velocity, coordinate: motor, scale: r, unit: m/s}
