# True parameters of synthetic_sweep_0p1_500hz.csv (overrides of problems/iibm_axis1/model.yaml;
# all other parameters at their Table 1 values). Perturbed from Table 1 so that the fit has
# something to find: gain as calibrated against eq. (1) (order 16.8), motor friction x7, bearing
# friction -21 %, inductance -14 %, belt stiffness -16 %. The structure stiffness K_b stays at
# Table 1: its modes (damping ratio ~5e-4) are far narrower than the 2.9 % point spacing of the
# sweep, so a fit of K_b has spurious minima where a peak lands on a noisy point.
parameters:
  amplifier_gain: 16.0
  b_m: 0.05
  b_f: 60.0
  L_a: 0.0125
  K_belt: 1.3e7
  K_b: 2.05e4      # = Table 1 (unchanged; listed so that a fit of K_b can be checked)
