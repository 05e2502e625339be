# Calibrated by frlq identify (configs/identify_iibm_from_frf.yaml, status ok) from results/frf_iibm_closed_loop/frf.csv.
parameters:
  L_a: 0.012500257883958504
  amplifier_gain: 15.999654660225179
  b_f: 60.005410439647086
  b_m: 0.049994839242803159
