# Tuning along the stroke: each job tunes the FRLQ weights for one carriage position (instead of
# the worst of three), for two optimizer seeds and two weight orders (first-order and
# first-order + peak). 3 x 2 x 2 = 12 `frlq tune` jobs, run on all local cores with
#   frlq batch configs/batch_stroke_sweep.yaml
# or across ranks/hosts with
#   mpirun -n 4 frlq batch configs/batch_stroke_sweep.yaml
# A killed batch resumes where it stopped when run again (finished jobs are skipped).
batch_name: stroke_sweep
kind: tune
output_directory: results/batch_stroke_sweep
sweep:
  base_config: [configs/tune_iibm_frlq.yaml, configs/tune_iibm_frlq_peak.yaml]
  models.sweep.carriage_offset_m: [[-0.2794], [0.0], [0.2794]]
  optimizer.seed: [1, 2]
summary_columns:
  tune_status: /status
  spec_met: /spec_met
  settling_time_s: /worst_case/settling_time_s
  overshoot_fraction: /worst_case/overshoot_fraction
  feedback_disturbance_counts: /worst_case/feedback_disturbance_counts
  alpha_s: /design/alpha_s
  beta_s: /design/beta_s
  q: /design/q
report:
  - {x: models.sweep.carriage_offset_m, y: settling_time_s, group_by: base_config,
     title: Settling time along the stroke, x_label: "carriage offset [m]",
     y_label: "settling time [s]"}
  - {x: models.sweep.carriage_offset_m, y: feedback_disturbance_counts, group_by: base_config,
     title: Response to the 36 rad/s feedback disturbance, x_label: "carriage offset [m]",
     y_label: "steady-state amplitude [counts]"}
