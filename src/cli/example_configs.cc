#include "cli/example_configs.h"

namespace frlq::cli {
namespace {

// Keys and meanings: docs/config_reference.md (checked against the loaders by a test).
constexpr const char* kIdentify = R"yaml(# Example `frlq identify` config (docs/config_reference.md, "identify config").
# Fits named parameters of a problem's truth model to a measured frequency response.
output_directory: results/identify_example    # result folder (created; refuses to overwrite others)
problem: problems/two_mass_belt               # problem folder (model.yaml, design_model.yaml, spec.yaml)
measured_output: motor_position_m             # model output the data measure
data:
  file: problems/two_mass_belt/data/sweep_0p5_300hz.csv   # CSV: frequency_hz, omega_rad_s, real, imag
free_parameters:                              # model parameters to fit, with bounds
  K_u: {lower: 0.1, upper: 10.0, scale: log}  # initial: the model's value unless given
  b_c: {lower: 0.5, upper: 500.0, scale: log}
  EA: {initial: 6.0e4, lower: 5.0e3, upper: 5.0e5, scale: log}
  b_belt: {lower: 0.5, upper: 500.0, scale: log}
fit:
  residual: log_magnitude_phase               # compare log|H| and phase
  loss: none                                  # none | huber (with loss_scale) | ...
  starts: 2                                   # multistart count
  seed: 1
calibration:
  unidentifiable: initial                     # parameters the data cannot determine stay at their initial value
)yaml";

constexpr const char* kTune = R"yaml(# Example `frlq tune` config (docs/config_reference.md, "tune config").
# Spec-driven tuning of a first-order FRLQ weight on the two-mass belt axis.
description: example FRLQ tuning
output_directory: results/tune_example
problem: problems/two_mass_belt
# parameters_file: results/identify_example/calibrated_parameters.yaml   # identified parameters
parameter_values: {b_c: 16.0}                 # inline parameter values (name -> value)
design_model: rigid                           # a model of design_model.yaml (default: its default)
design:
  controller: frlq                            # frlq | pd
  variables:                                  # each: {value} fixed or {initial, lower, upper, scale}
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
    r: {value: 1.0}
models:                                       # judge every design on several truth models
  sweep:
    position_offset_m: [-0.15, 0.0, 0.15]     # any named model parameter
  samples: {count: 0, seed: 1}                # random draws around the nominal (relative_sd per parameter)
evaluation:
  horizon_s: 1.6                              # simulated step length, s
  servo_rate_hz: 2000                         # sampled-data controller; 0 = continuous
  discretization: zoh                         # zoh | tustin
objective: feedback_disturbance               # settling_time | feedback_disturbance | forward_disturbance | peak_command | tracking_error
constraints:                                  # limits come from spec.yaml; a number here may only tighten one
  command_limit_v: 9.0
optimizer:
  backend: nlopt                              # nlopt | ipopt
  seed: 1
  num_starts: 1
  max_evaluations: 300
  nlopt: {global_algorithm: ISRES, local_algorithm: COBYLA, global_max_evaluations: 150, local_max_evaluations: 150}
verification:                                 # optional (or --verify N): evidence the optimum is global
  samples: 256                                # Latin-hypercube sample of the free variables (log ones in log)
  seed: 1
  objective_tolerance: 1.0e-3                 # a feasible sample better by more than this = finding
  landscape: [alpha_s, q]                     # landscape.csv over two free variables, the others at the optimum
  landscape_points: 31                        # per axis; 0 = no landscape
)yaml";

constexpr const char* kEvaluate = R"yaml(# Example `frlq evaluate` config (docs/config_reference.md, "evaluate config").
# Evaluates given FRLQ designs and a PD baseline on the problem's models.
description: example evaluation
output_directory: results/evaluate_example
problem: problems/two_mass_belt
design_model: rigid
evaluation:
  servo_rate_hz: 2000
  discretization: zoh
  horizon_s: 1.6
pd:                                           # the PD baseline: fixed gains or a grid search
  gains: {kp_per_m: 30.0, kd_per_m_s: 3.0}
designs:                                      # FRLQ designs: weight time constants and LQ weights
  - {name: example, alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000}
)yaml";

constexpr const char* kRun = R"yaml(# Example `frlq run PROBLEM_DIR --config FILE` config (docs/config_reference.md, "run config").
# identify -> tune (each tune config) -> report, for one problem.
description: example main job
output_directory: results/run_example
identify: configs/identify_two_mass_belt.yaml
identify_acceptance:                          # the fit must match the data this well, or the run stops
  rms_magnitude_error_db_max: 1.0
  rms_phase_error_deg_max: 5.0
tune:
  - configs/tune_two_mass_belt_frlq.yaml
  - configs/tune_two_mass_belt_pd.yaml
labels:                                       # one per tune config, for the report
  - tuned FRLQ
  - tuned PD
reference_designs:                            # fixed FRLQ designs evaluated the same way
  - {label: "hand design", alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000.0}
)yaml";

constexpr const char* kBatch = R"yaml(# Example `frlq batch` spec (docs/config_reference.md, "batch spec").
# Runs a base config over a grid of key overrides and tabulates the results.
batch_name: example_sweep
kind: tune                                    # tune | evaluate | identify
output_directory: results/batch_example
base_config: configs/tune_two_mass_belt_frlq.yaml
sweep:                                        # dotted key of the base config -> values
  optimizer.seed: [1, 2]
summary_columns:                              # column -> JSON pointer into each job's result
  spec_met: /spec_met
report:
  - {x: optimizer.seed, y: spec_met, title: Spec met by seed, x_label: seed, y_label: spec met}
)yaml";

}  // namespace

std::string ExampleConfig(std::string_view command) {
  if (command == "identify") return kIdentify;
  if (command == "tune") return kTune;
  if (command == "evaluate") return kEvaluate;
  if (command == "run") return kRun;
  if (command == "batch") return kBatch;
  return "";
}

std::vector<std::string> CommandsWithExampleConfig() {
  return {"identify", "tune", "evaluate", "run", "batch"};
}

}  // namespace frlq::cli
