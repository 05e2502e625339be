# Calibrated by frlq identify (configs/identify_iibm_synthetic.yaml, status ok) from problems/iibm_axis1/data/synthetic_sweep_0p1_500hz.csv.
# K_b is not identifiable from these data; written moved back towards its initial value along the undetermined directions (determined combinations kept).
parameters:
  K_b: 20198.362440932029
  K_belt: 13003449.144684246
  L_a: 0.01254855335173974
  amplifier_gain: 16.052792288550062
  b_f: 61.683351420948014
  b_m: 0.049262990037486867
