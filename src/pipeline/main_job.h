// The main job, `frlq run <problem>`: identify the calibrated model from the shipped data, tune
// the FRLQ designs and the PD baseline on it, evaluate the paper's design, and write the
// spec-compliance report.
//
// configs/run_<problem name>.yaml (the default for `frlq run problems/<name>`):
//   output_directory: results/run_iibm_axis1
//   identify: configs/identify_iibm.yaml
//   tune: [configs/tune_iibm_frlq.yaml, configs/tune_iibm_frlq_peak.yaml,
//   configs/tune_iibm_pd.yaml] labels: ["tuned FRLQ (first order)", "tuned FRLQ (first order +
//   peak)", "tuned PD"] paper_design: {alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000.0}
// The tune configs must read the identify run's calibrated_parameters.yaml (their `parameters`
// key); the first tune config's evaluation settings and constraints are used for the report.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "control/frequency_weight.h"

namespace frlq {

struct MainJobConfig {
  std::string path;
  std::string text;
  std::string output_directory;
  std::string problem_directory;
  std::string identify_config;
  std::vector<std::string> tune_configs;
  std::vector<std::string> labels;
  FrlqWeights paper_weights;
};

/// Loads and validates (InputError naming file, key, value).
MainJobConfig LoadMainJobConfig(const std::string& path, const std::string& problem_directory);

struct MainJobOutcome {
  bool fit_converged = false;
  std::vector<std::string> tune_status;  ///< per tune config: spec_met / spec_not_met / ...
  bool all_specs_met = false;            ///< every FRLQ design (the PD is a baseline)
  std::string report_path;
  std::string summary;  ///< readable lines for the terminal
};

/// Runs the steps in order, writing each step's results directory and finally
/// <output_directory>/report.html and run.json (atomically). `log` receives progress lines.
MainJobOutcome RunMainJob(const MainJobConfig& config, const std::string& command_line,
                          const std::function<void(const std::string&)>& log);

}  // namespace frlq
