// A whole tuning run: build the truth models and the problem from a config, minimize with the
// configured backend, evaluate the best design in detail on every truth model, and write the
// results directory atomically.
//
// results/<run>/ (TuningConfig::output_directory):
//   result.json    schema frlq.tuning_result (docs/results.md): status, spec_met (the problem's
//                  spec), constraints_met and tightened_limits (the config's stricter limits),
//                  design values in physical units, per-model evaluations (the one
//                  DesignEvaluation schema, control/design_evaluation_json.h), worst case,
//                  optimizer summary, provenance (config text, seeds, version, git commit)
//   controller.json  the continuous controller and its sampled form (state space)
//   history.csv    convergence history (evaluation, start, time, objective, violation, best)
//   summary.txt    the verdicts, the design in physical units, a table of the metrics and the
//                  optimizer's report (without its internal [0, 1] coordinates)
//   config.yaml    a verbatim copy of the config
//   landscape.csv  with `verification` (or --verify N) and a landscape: objective and feasibility
//                  over two free variables, the others at the optimum (tuning_verification.h)
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/design_evaluator.h"
#include "core/provenance.h"
#include "tune/optimizer_summary.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"
#include "tune/tuning_verification.h"

namespace frlq {

/// Version of result.json's layout; bumped on any change a reader could notice.
inline constexpr int kTuningResultSchemaVersion = 3;

enum class TuningStatus {
  kSpecMet,          ///< the best design meets the spec (and the config's limits) everywhere
  kSpecNotMet,       ///< the optimizer finished but the best design violates the spec somewhere
  kOptimizerFailed,  ///< no usable point (callback error, invalid problem, backend failure)
  /// The optimizer stopped on a budget (evaluations or time) before its convergence test: the
  /// best design found is reported with its own spec verdict (TuningOutcome::spec_met_on_all_models),
  /// but it is not shown to be the optimum (a stop on a budget is not convergence).
  kNotConverged,
};
const char* ToString(TuningStatus status);

struct TuningRunOptions {
  /// Receives the optimizer's progress (the CLI prints a line on stderr). May be empty.
  std::function<void(const ProgressReport&)> progress;
};

/// The tuned design judged on independent draws from the identification's covariance
/// (models.from_identification.validation_samples): the spec yield over plausible plants.
struct RobustnessValidation {
  std::string identification_file;
  std::uint64_t seed = 0;       ///< of the validation draws (ValidationSeed)
  int draws = 0;                ///< validation draws
  int plants = 0;               ///< draws x sweep combinations evaluated
  int spec_met = 0;             ///< plants on which the design meets the spec
  double worst_settling_time_s = 0.0;  ///< +inf when a plant never settles
  double worst_overshoot_fraction = 0.0;
  double worst_peak_command = 0.0;
  double worst_objective_metric = 0.0;  ///< physical units (ObjectiveUnit)
  std::vector<std::string> not_sampled;  ///< fitted parameters the data did not determine
  /// "spec met on 200/200 plausible plants (draws from FILE), worst settling 0.497 s".
  std::string Line() const;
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
  /// The problem's spec met by the best design on every truth model (the verdict `frlq
  /// evaluate` gives for the same design and model).
  bool spec_met_on_all_models = false;
  /// The config's constraints (the spec, possibly tightened) met on every truth model.
  bool constraints_met_on_all_models = false;
  /// Evaluations (of summary.history) whose objective or constraint violation was not finite:
  /// designs the evaluator refused (no stabilizing synthesis, a closed loop unstable on a truth
  /// model). Many of them mean the optimizer ran into a boundary it cannot see as a constraint.
  std::int64_t refused_evaluations = 0;
  /// Present with models.from_identification and validation_samples > 0.
  std::optional<RobustnessValidation> validation;
  /// Present with config.verification.enabled and a point from the optimizer: the sample of the
  /// design space against the optimizer's point (a `sample_better` verdict is a finding, kept).
  std::optional<TuningVerification> verification;
  /// The limits the config tightened (copied from TuningConstraints).
  std::vector<TightenedLimit> tightened;
  /// Rows the optimizer saw (TuningProblem::num_constraints) and the constraint window in effect
  /// (EffectiveConstraintWindowS, s; 0 = one row per constraint sample).
  int constraint_rows = 0;
  double constraint_window_s = 0.0;
  /// Wall time of each stage of RunTuning, s, in run order: truth_models, problem (evaluators
  /// and the reference objective), optimizer, detailed_evaluation, validation, verification
  /// (absent stages are left out); WriteTuningResults appends nonlinear_verification.
  std::vector<std::pair<std::string, double>> stage_wall_time_s;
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
/// The best design's variables in physical units, one per line ("(fixed)" for fixed ones).
std::string FormatDesignValues(const TuningConfig& config, const TuningOutcome& outcome);
/// An optimizer report without its "x:" line (the optimizer's internal [0, 1] coordinates).
std::string WithoutOptimizerCoordinates(const std::string& report);

/// Whether an evaluation meets a set of (possibly tightened) constraints: settling time,
/// overshoot, steady-state error, command limit, margins, and a tightened settling band on the
/// recorded response. False when not evaluated.
bool MeetsConstraints(const DesignEvaluation& evaluation, const TuningConstraints& constraints);

/// Unit of the objective metric ("s", "m", "v", "m2_s").
const char* ObjectiveUnit(TuningObjective objective);

}  // namespace frlq
