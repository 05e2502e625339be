// The main job, `frlq run <problem>`: identify the calibrated model from the shipped data, tune
// the designs on it, evaluate the tuned designs and the config's reference designs, and write the
// spec-compliance report.
//
// configs/run_<problem name>.yaml (the default for `frlq run problems/<name>`):
//   output_directory: results/run_axis
//   identify: configs/identify_axis.yaml
//   identify_acceptance: {rms_magnitude_error_db_max: 3, rms_phase_error_deg_max: 30}  # optional
//   tune: [configs/tune_axis_frlq.yaml, configs/tune_axis_pd.yaml]
//   labels: ["tuned FRLQ", "tuned PD"]
//   reference_designs:            # optional FRLQ designs evaluated beside the tuned ones
//     - {label: "reference design", alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000.0}
//
// The chain is checked before any computation: every tune config's `problem` must be the
// problem `frlq run` was given, and its parameters_file the calibrated_parameters.yaml the
// identify step writes. The run stops with status identification_failed (no tuning) when the fit
// did not converge or the calibrated model misses the acceptance thresholds. The first tune
// config's evaluation settings are used for the report; the spec is the problem's.
//
// Deprecated, accepted for one release with a warning: paper_design {alpha_s, beta_s, r, q}
// (reference_designs).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "control/design_evaluator.h"
#include "control/frequency_weight.h"
#include "identify/frequency_fit.h"
#include "tune/optimizer_options.h"
#include "tune/tuning_config.h"

namespace frlq {

struct MainJobConfig {
  std::string path;
  std::string text;
  std::string output_directory;
  std::string problem_directory;
  std::string identify_config;
  std::vector<std::string> tune_configs;
  std::vector<std::string> labels;
  /// Designs evaluated beside the tuned ones (label, weights).
  std::vector<std::pair<std::string, FrlqWeights>> reference_designs;
  /// Acceptance of the identification: largest RMS errors of the calibrated model against the
  /// data (dB, deg). Defaults: 3 dB and 30 deg, loose enough for an honest fit of a structural
  /// model, tight enough to catch a fit that converged to the wrong thing.
  double rms_magnitude_error_db_max = 3.0;
  double rms_phase_error_deg_max = 30.0;
};

/// Loads and validates (InputError naming file, key, value).
MainJobConfig LoadMainJobConfig(const std::string& path, const std::string& problem_directory);

enum class MainJobStatus {
  kCompleted,             ///< every step ran (whether the designs meet the spec: all_specs_met)
  kIdentificationFailed,  ///< the fit did not converge or misses the acceptance: no tuning
};
const char* ToString(MainJobStatus status);

/// Version of run.json's layout; bumped on any change a reader could notice.
inline constexpr int kRunResultSchemaVersion = 2;

struct MainJobOutcome {
  MainJobStatus status = MainJobStatus::kCompleted;
  std::string message;
  bool fit_converged = false;
  std::vector<std::string> tune_status;  ///< per tune config: spec_met / spec_not_met / ...
  bool all_specs_met = false;            ///< every FRLQ design (the PD is a baseline)
  std::string report_path;
  std::string summary;  ///< readable lines for the terminal
};

/// The evaluator of the report step: the problem's spec on `truth`, with the reference tune
/// config's evaluation settings and margins, poles and series recorded
/// (MakeDetailedEvaluationOptions), i.e. the settings `frlq tune` and `frlq evaluate` use.
DesignEvaluator MakeRunEvaluator(const StateSpace& truth, const StateSpace& design_model,
                                 const Spec& spec, const EvaluationSettings& settings);

/// What RunMainJob reports while it runs, on the calling thread; every member may be empty.
struct MainJobProgress {
  /// A new step: "[1/4] identify: configs/identify_axis.yaml", "[2/4] tune 1/2: ...",
  /// "[3/4] evaluate ...", "[4/4] report".
  std::function<void(const std::string&)> stage;
  /// The identify step's fit (FrequencyFitOptions::progress; it does not change the fit).
  std::function<void(const FitProgress&)> fit;
  /// Each tune step's optimizer (TuningRunOptions::progress).
  std::function<void(const ProgressReport&)> tune;
};

/// Runs the steps in order, writing each step's results directory and finally
/// <output_directory>/report.html and run.json (atomically), reporting to `progress`.
MainJobOutcome RunMainJob(const MainJobConfig& config, const std::string& command_line,
                          const MainJobProgress& progress);
/// The same with only the step lines (MainJobProgress::stage = log).
MainJobOutcome RunMainJob(const MainJobConfig& config, const std::string& command_line,
                          const std::function<void(const std::string&)>& log);

}  // namespace frlq
