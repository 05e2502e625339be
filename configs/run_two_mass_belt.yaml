# The main job on the second shipped problem (`frlq run problems/two_mass_belt`): identify the
# two-mass belt model from its synthetic sweep, tune the FRLQ design and the PD baseline on it
# (worst case over three carriage positions), and write the spec-compliance report. Same shape
# as configs/run_iibm_axis1.yaml; small budgets so that it is also the CI job.
description: two-mass belt axis main job
output_directory: results/run_two_mass_belt
identify: configs/identify_two_mass_belt.yaml
identify_acceptance:             # the fit must match the data this well, or the run stops
  rms_magnitude_error_db_max: 1.0
  rms_phase_error_deg_max: 5.0
tune:
  - configs/tune_two_mass_belt_frlq.yaml
  - configs/tune_two_mass_belt_pd.yaml
labels:
  - tuned FRLQ (first-order weight)
  - tuned PD
