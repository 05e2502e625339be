# Calibrated by frlq identify (configs/identify_iibm_synthetic.yaml, run identify_iibm_synthetic, status converged) from problems/iibm_axis1/data/synthetic_sweep_0p1_500hz.csv.
parameters:
  K_belt: 13003450.905208265
  L_a: 0.01255134596999055
  amplifier_gain: 16.0565341780746
  b_f: 61.461332931236846
  b_m: 0.049364361936473859
