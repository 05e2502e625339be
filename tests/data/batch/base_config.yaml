# Base config for the batch tests: the shape of a frlq run config (top-level output_directory,
# nested maps, a sequence) plus the `fake:` block read by tests/batch/fake_frlq_job.cc.
output_directory: results/should_be_replaced
optimizer:
  backend: nlopt
  seed: 1
models:
  carriage_offsets_m: [0.0]
stages:
  - {gain: 1.0}
  - {gain: 2.0}
fake:
  value: 1.0
  exit_code: 0
