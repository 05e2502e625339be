# The main job on the shipped IIBM problem (`frlq run problems/iibm_axis1`, scripts/run.sh):
# identify the calibrated 13th-order model from the eq. (1) data, tune the FRLQ designs and the
# PD baseline on it (worst case over three carriage positions), evaluate the paper's Table 2
# design the same way, and write the spec-compliance report.
description: IIBM axis 1 main job
output_directory: results/run_iibm_axis1
identify: configs/identify_iibm.yaml
identify_acceptance:             # the fit must match the data this well, or the run stops
  rms_magnitude_error_db_max: 1.0
  rms_phase_error_deg_max: 10.0
tune:
  - configs/tune_iibm_frlq.yaml
  - configs/tune_iibm_frlq_peak.yaml
  - configs/tune_iibm_pd.yaml
labels:
  - tuned FRLQ (first-order weight)
  - tuned FRLQ (first-order + peak weight)
  - tuned PD
reference_designs:
  - {label: "paper design (Table 2: α 0.02, β 0.2, r 1, q 1000)",
     alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000.0}
