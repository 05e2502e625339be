// A whole tuning run: build the truth models and the problem from a config, minimize with the
// configured backend, evaluate the best design in detail on every truth model, and write the
// results directory atomically.
//
// results/<run>/ (TuningConfig::output_directory):
//   result.json    status, spec_met, design values, gains, per-model evaluations, worst case,
//                  optimizer summary, provenance (config text, seeds, version, git commit)
//   controller.json  the continuous controller and its sampled form (state space)
//   history.csv    convergence history (evaluation, start, time, objective, violation, best)
//   summary.txt    the optimizer's FullReport() and a readable table of the metrics
//   config.yaml    a verbatim copy of the config
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/design_evaluator.h"
#include "core/provenance.h"
#include "tune/optimizer_summary.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"

namespace frlq {

enum class TuningStatus {
  kSpecMet,          ///< the best design meets the spec on every truth model
  kSpecNotMet,       ///< the optimizer finished but the best design violates the spec somewhere
  kOptimizerFailed,  ///< no usable point (callback error, invalid problem, backend failure)
};
const char* ToString(TuningStatus status);

struct TuningRunOptions {
  /// Receives the optimizer's progress (the CLI prints a line on stderr). May be empty.
  std::function<void(const ProgressReport&)> progress;
};

struct TuningOutcome {
  TuningStatus status = TuningStatus::kOptimizerFailed;
  std::string message;
  OptimizationSummary summary;
  std::map<std::string, double> design_values;  ///< physical values of every design variable
  std::vector<TruthModel> models;               ///< labels and plants
  std::vector<DesignEvaluation> evaluations;    ///< best design on each model, in detail
  double worst_objective_metric = 0.0;          ///< physical units (s, m, ...)
  double objective_reference = 1.0;
  std::vector<std::string> warnings;
  bool spec_met() const { return status == TuningStatus::kSpecMet; }
  /// result.json content without provenance.
  nlohmann::json ToJson(const TuningConfig& config) const;
};

/// Runs the optimization. Throws InputError for inputs the config loader could not check (a
/// parameter file, output names the plant lacks); numerical failures are statuses.
TuningOutcome RunTuning(const TuningConfig& config, const TuningRunOptions& options = {});

/// Writes config.output_directory atomically (ResultDirectory).
void WriteTuningResults(const TuningConfig& config, const TuningOutcome& outcome,
                        const Provenance& provenance);

/// Text table of the per-model metrics of an outcome.
std::string FormatTuningTable(const TuningOutcome& outcome);

}  // namespace frlq
