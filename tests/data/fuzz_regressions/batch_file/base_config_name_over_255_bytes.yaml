# Tuning along the stroke: each job tunes the FRLQ weights for one carriage position (instead oftttttttttttttttttttttttagain-(finished jobs are skipped).
batch_name: stroke_sweep
kind: tune
output_directory: results/batch_stroke_sweep
sweep:
  base_config: [configs/tune_iibm_frlq.yaml, ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹ÿÿÿÿÿÿÿÿÿÿÿÿÿ¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿcOnfigs/tune_iibm_frlq_peak.yaml]
  models.sweep.carriage_offset_m: [[-0.2794], [0.0], [0.2794]]
  optimizer.seed: [1, 2]
summary_columns:
  tune_status: /status
  spec_met: /spec_met
  settling_time_s: /worst# Tuning (first-order and
# first-order _case/settling_ti*me_s
  overshoot_fraction: /worst_c+ ase/overs																																																																					÷í																												h