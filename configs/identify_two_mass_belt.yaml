# Fit the two-mass belt axis model (problems/two_mass_belt/model.yaml) to its synthetic measured
# sweep (0.5-300 Hz, 200 points, 1 % multiplicative complex noise; made by
# problems/two_mass_belt/data/make_data.py; truth in data/true_parameters.yaml). Starts from the
# nominal (example) values. The inertias, the pulley radius and the spans are known from the
# drawing and stay fixed; the torque gain, the guide friction and the belt's rigidity and
# damping are what a sweep of the motor encoder determines (the belt mode at ~90 Hz is inside
# the band).
output_directory: results/identify_two_mass_belt
problem: problems/two_mass_belt
measured_output: motor_position_m
data:
  file: problems/two_mass_belt/data/sweep_0p5_300hz.csv
free_parameters:
  K_u: {lower: 0.1, upper: 10.0, scale: log}
  b_c: {lower: 0.5, upper: 500.0, scale: log}
  EA: {lower: 5.0e3, upper: 5.0e5, scale: log}
  b_belt: {lower: 0.5, upper: 500.0, scale: log}
fit:
  residual: log_magnitude_phase
  loss: none
  starts: 2
  seed: 1
calibration:
  unidentifiable: initial
