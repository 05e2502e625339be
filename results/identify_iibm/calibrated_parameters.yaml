# Calibrated by frlq identify (configs/identify_iibm.yaml, run identify_iibm, status converged) from problems/iibm_axis1/data/eq1_analyzer_0p1_6hz.csv.
# K_belt is not identifiable from these data; written at its initial value.
parameters:
  K_belt: 15440000
  L_a: 0.00043233224684418014
  amplifier_gain: 16.830673858611586
  b_f: 13.173656535280136
  b_m: 0.071569788494277461
