# Calibrated by frlq identify (configs/identify_iibm_synthetic.yaml, status ok) from problems/iibm_axis1/data/synthetic_sweep_0p1_500hz.csv.
# K_b is not identifiable from these data; written moved back towards its initial value along the undetermined directions (determined combinations kept).
parameters:
  K_b: 20201.546638445354
  K_belt: 13002609.988362588
  L_a: 0.012550985763362369
  amplifier_gain: 16.052645551079756
  b_f: 62.948378820614408
  b_m: 0.048961478947455735
