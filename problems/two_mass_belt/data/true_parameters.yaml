# True parameters of sweep_0p5_300hz.csv (overrides of problems/two_mass_belt/model.yaml; all
# other parameters at their nominal values). Perturbed from the nominal ones so that the fit has
# something to find: torque gain -10 %, guide friction +20 %, belt rigidity -17 %, belt damping
# -25 %.
parameters:
  K_u: 0.9
  b_c: 18.0
  EA: 5.0e4
  b_belt: 12.0
