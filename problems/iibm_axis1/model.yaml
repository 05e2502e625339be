# IIBM axis 1 (Lee & Rutherford 1999, Section 3, eq. (2), Table 1): 13-state lumped model.
# SI units throughout. Decisions (see README.md in this directory):
#  - motor + pulley 1 are one coordinate (motor angle theta_m; pulley 1 angle = theta_m / GR);
#  - belt segments by geometry: p1->carriage and carriage->p2 (0.6858 m each at centre of stroke),
#    return run p1->p2 (1.3716 m); k = EA / L with EA = K_belt * L_segment from Table 1;
#  - the linear-bearing friction b_f couples the carriage and beam M3 (the missing A12/A21);
#  - the structure's feet (beams M1, M2) are tied to ground by k_ground, b_ground (our
#    assumption; model_free_structure.yaml is the printed, ungrounded structure);
#  - the command u drives the armature voltage through amplifier_gain (1: the raw Table 1 model).
name: iibm_axis1
description: >
  Belt-driven first axis of the IIBM: DC motor (armature current state) driving pulley 1 through
  a gear box, a stainless belt (three elastic segments) carrying the carriage (lumped 2nd/3rd axes
  and end effector), the carriage riding on a linear bearing on beam M3 of a three-beam structure.

parameters:
  # Motor (Table 1)
  J_m: {value: 0.00396, unit: kg*m^2, description: "motor inertia (Table 1 prints N-m^2)"}
  b_m: {value: 7.12e-3, unit: N*m*s/rad, description: "motor viscous damping"}
  R_a: {value: 1.765, unit: ohm, description: "armature resistance"}
  L_a: {value: 14.6e-3, unit: H, description: "armature inductance"}
  GR: {value: 3.1, unit: "1", description: "gear ratio, motor angle / pulley 1 angle"}
  K_e: {value: 0.467, unit: V*s/rad, description: "back-emf constant"}
  K_t: {value: 0.468, unit: N*m/A, description: "torque constant"}
  # Pulleys (Table 1; both pulleys identical)
  R: {value: 0.0508, unit: m, description: "pulley radius"}
  J_p: {value: 1.46e-4, unit: kg*m^2, description: "pulley inertia (each pulley; Table 1 prints N-m^2)"}
  b_p: {value: 0.01472, unit: N*m*s/rad, description: "pulley bearing viscous damping (each pulley)"}
  # Carriage (lumped mass of the 2nd and 3rd axes and end effector)
  M: {value: 14.97, unit: kg, description: "carriage mass (2nd and 3rd axes, end effector)"}
  b_f: {value: 76.099, unit: N*s/m, description: "linear-bearing viscous friction between carriage and beam M3 (Table 1 prints N-m-s/radian)"}
  # Belt (Table 1 gives stiffnesses at centre of stroke)
  K_belt: {value: 1.544e7, unit: N/m, description: "stiffness of a 0.6858 m belt segment (Table 1 K1 = K3; EA = K_belt * L_segment = 1.0589e7 N; Table 1's K2 = 7.718e6 N/m at 1.3716 m is the same EA within 0.03 %)"}
  L_segment: {value: 0.6858, unit: m, description: "length of each belt segment beside the carriage at centre of stroke"}
  L_return: {value: 1.3716, unit: m, description: "length of the return run between the pulleys (constant)"}
  carriage_offset_m: {value: 0.0, unit: m, description: "carriage position relative to centre of stroke, positive towards pulley 2 (lengthens the pulley1-carriage segment); |offset| < L_segment"}
  # Structure (Table 1)
  M_1: {value: 62.79, unit: kg, description: "beam M1 (Table 1: 1st vertical beam)"}
  M_2: {value: 51.18, unit: kg, description: "beam M2 (Table 1: horizontal beam)"}
  M_3: {value: 62.79, unit: kg, description: "beam M3 carrying the linear bearing (Table 1: 2nd vertical beam; the text calls it the horizontal beam)"}
  K_b: {value: 2.05e4, unit: N/m, description: "structure spring between M3 and M1 and between M3 and M2"}
  b_b: {value: 3.12e-4, unit: N*s/m, description: "structure damper between M3 and M1 and between M3 and M2 (Table 1 prints kg-m-s/radian)"}
  k_ground: {value: 2.05e4, unit: N/m, description: "ASSUMPTION (not in the paper): stiffness from each of M1, M2 to ground, taken equal to K_b"}
  b_ground: {value: 3.12e-4, unit: N*s/m, description: "ASSUMPTION (not in the paper): damping from each of M1, M2 to ground, taken equal to b_b"}
  # Input
  amplifier_gain: {value: 1.0, unit: V/command, description: "armature volts per unit of command u (1: u is the motor voltage, as in the paper)"}

coordinates:
  - name: motor
    symbol: theta_m
    kind: rotational
    inertia: "J_m + J_p / GR^2"
    group: drive
    description: "motor shaft angle (the paper's theta_p1); motor and pulley 1 lumped through the gear, J_eq"
  - name: pulley2
    symbol: theta_p2
    kind: rotational
    inertia: J_p
    group: drive
    description: "idler pulley angle"
  - name: carriage
    symbol: x
    kind: translational
    mass: M
    group: drive
    description: "carriage position against ground (the paper's controlled variable x, y = x)"
  - name: beam3
    symbol: x3
    kind: translational
    mass: M_3
    group: structure
    description: "beam M3, carrying the linear bearing"
  - name: beam1
    symbol: x1
    kind: translational
    mass: M_1
    group: structure
    description: "beam M1 (a foot of the structure)"
  - name: beam2
    symbol: x2
    kind: translational
    mass: M_2
    group: structure
    description: "beam M2 (a foot of the structure)"

springs:
  # Stretch of each belt segment: (belt speed at one end) - (other end); pulley 1 surface moves
  # R * theta_m / GR.
  - name: belt_pulley1_carriage
    between: [carriage, motor]
    ratios: [1, "R / GR"]
    axial_rigidity: "K_belt * L_segment"
    length: "L_segment + carriage_offset_m"
    description: "the paper's K1 (p1 to carriage)"
  - name: belt_carriage_pulley2
    between: [pulley2, carriage]
    ratios: [R, 1]
    axial_rigidity: "K_belt * L_segment"
    length: "L_segment - carriage_offset_m"
    description: "the paper's K2 in the printed matrix (carriage to p2); Table 1 mislabels it"
  - name: belt_return_run
    between: [motor, pulley2]
    ratios: ["R / GR", R]
    axial_rigidity: "K_belt * L_segment"
    length: L_return
    description: "the paper's K3 in the printed matrix (p1 to p2)"
  - {name: structure_beam3_beam1, between: [beam3, beam1], stiffness: K_b}
  - {name: structure_beam3_beam2, between: [beam3, beam2], stiffness: K_b}
  - {name: ground_beam1, between: [beam1, ground], stiffness: k_ground, description: "assumption"}
  - {name: ground_beam2, between: [beam2, ground], stiffness: k_ground, description: "assumption"}

dampers:
  - {name: motor_and_pulley1_bearings, between: [motor, ground], damping: "b_m + b_p / GR^2", description: "b_eq"}
  - {name: pulley2_bearing, between: [pulley2, ground], damping: b_p}
  - {name: linear_bearing, between: [carriage, beam3], damping: b_f}
  - {name: structure_beam3_beam1_damper, between: [beam3, beam1], damping: b_b}
  - {name: structure_beam3_beam2_damper, between: [beam3, beam2], damping: b_b}
  - {name: ground_beam1_damper, between: [beam1, ground], damping: b_ground, description: "assumption"}
  - {name: ground_beam2_damper, between: [beam2, ground], damping: b_ground, description: "assumption"}

motor:
  coordinate: motor
  ratio: 1
  resistance: R_a
  inductance: L_a
  back_emf: K_e
  torque_constant: K_t
  amplifier_gain: amplifier_gain

outputs:
  - {name: carriage_position_m, quantity: position, coordinate: carriage, unit: m,
     description: "carriage against ground (default feedback; the paper's y = x)"}
  - {name: carriage_velocity_m_s, quantity: velocity, coordinate: carriage, unit: m/s}
  - {name: motor_position_m, quantity: position, coordinate: motor, scale: "R / GR", unit: m,
     description: "motor encoder, carriage-equivalent (R/GR * theta_m)"}
  - {name: motor_velocity_m_s, quantity: velocity, coordinate: motor, scale: "R / GR", unit: m/s}
  - {name: carriage_vs_beam_m, quantity: position, coordinate: carriage, relative_to: beam3,
     unit: m, description: "carriage against the frame (beam M3)"}
  - {name: beam1_position_m, quantity: position, coordinate: beam1, unit: m,
     description: "beam M1 (the output of the paper's Fig. 6)"}
