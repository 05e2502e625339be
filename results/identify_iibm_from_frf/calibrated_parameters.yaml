# Calibrated by frlq identify (configs/identify_iibm_from_frf.yaml, status ok) from results/frf_iibm_closed_loop/frf.csv.
parameters:
  L_a: 0.012500257883963079
  amplifier_gain: 15.999654660235652
  b_f: 60.005410439913192
  b_m: 0.049994839242861369
