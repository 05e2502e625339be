# Low-order design models of the IIBM axis 1 (Lee & Rutherford 1999, eq. (1) and Section 4).
# States: carriage position (m) and velocity (m/s); input: the motor command u (V at unit
# amplifier gain); output: carriage position (m). Eq. (1) was measured with a signal analyzer up
# to ~6 Hz, from motor voltage to carriage position.
default: rounded
models:
  rounded:
    description: "eq. (1) rounded as the paper designs with: A = [0 1; 0 -25], B = [0; 9] (x/u = 9/(s(s+25)))"
    A: [[0, 1], [0, -25]]
    B: [[0], [9]]
    C: [[1, 0]]
    state_names: [carriage_position_m, carriage_velocity_m_s]
    input_names: [command]
    output_names: [carriage_position_m]
  exact:
    description: "eq. (1) as measured: x/u = 9.1095/(s(s+25.133))"
    A: [[0, 1], [0, -25.133]]
    B: [[0], [9.1095]]
    C: [[1, 0]]
    state_names: [carriage_position_m, carriage_velocity_m_s]
    input_names: [command]
    output_names: [carriage_position_m]
