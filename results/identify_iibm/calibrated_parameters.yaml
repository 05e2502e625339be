# Calibrated by frlq identify (configs/identify_iibm.yaml, status at_bound) from problems/iibm_axis1/data/eq1_analyzer_0p1_6hz.csv.
# b_f is at a bound of its search range.
# L_a is at a bound of its search range.
# K_belt is not identifiable from these data; written moved back towards its initial value along the undetermined directions (determined combinations kept).
parameters:
  K_belt: 15463428.770172998
  L_a: 9.9999999999999974e-06
  amplifier_gain: 16.797405050725494
  b_f: 0.10000000000000002
  b_m: 0.074456057648902119
