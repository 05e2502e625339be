# Low-order design model of the two-mass belt axis: the rigid-body approximation (belt
# infinitely stiff), x/u = K/(s(s + a)) with
#   K = K_u / (r (m_c + J_m / r^2))         = 1 / (0.02 * 8.75)       = 5.714 m/s^2 per V
#   a = (b_c + b_m / r^2) / (m_c + J_m / r^2) = (15 + 0.5) / 8.75      = 1.771 1/s
# at the nominal parameters of model.yaml (the identified values move both; see README.md).
default: rigid
models:
  rigid:
    description: "rigid-body approximation at the nominal parameters: x/u = 5.714/(s(s+1.771))"
    A: [[0, 1], [0, -1.771]]
    B: [[0], [5.714]]
    C: [[1, 0]]
    state_names: [carriage_position_m, carriage_velocity_m_s]
    input_names: [command]
    output_names: [carriage_position_m]
