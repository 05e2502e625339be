# Scaling benchmark of `frlq batch` with real work: 8 tuning runs of the speed-benchmark config
# (configs/bench_tune_iibm_frlq.yaml, ~0.6 s each), differing only in the optimizer seed.
batch_name: bench_tune
kind: tune
base_config: configs/bench_tune_iibm_frlq.yaml
output_directory: results/bench_batch_tune
sweep:
  optimizer.seed: [1, 2, 3, 4, 5, 6, 7, 8]
summary_columns:
  spec_met: /spec_met
  feedback_disturbance_counts: /worst_case/feedback_disturbance_counts
