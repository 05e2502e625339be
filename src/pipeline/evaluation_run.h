// A whole evaluation run (`frlq evaluate`): the PD baseline and the FRLQ designs of an
// EvaluationConfig on every evaluation model of the problem, judged against the problem's spec
// with the same evaluator settings `frlq tune` and `frlq run` use (MakeEvaluationOptions), and
// the results directory.
//
// Models: "design_model" (the design model with position and velocity outputs), "truth" (the
// problem's model.yaml, nominal parameters), "truth_calibrated" (with the config's
// parameters_file, when given).
//
// <output_directory>/ (docs/results.md):
//   result.json            schema frlq.evaluation_result: status, spec_met, per model and
//                          design the evaluation (schema frlq.design_evaluation), filter-form
//                          gains of first-order designs, disturbance ratios to the PD baseline
//   metrics.csv            one row per model and design, a unit in every column name
//   step_responses.csv     time series of every evaluated design on every model
//   disturbance_response.csv  step plus the problem's feedback disturbance on the truth model
//   designs.csv            the designs_file / --designs rows (when given)
//   NOTE.md                the config's note_template filled from result.json (when given)
//   provenance.json, config.yaml
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "control/design_evaluator.h"
#include "control/frlq_synthesis.h"
#include "core/provenance.h"
#include "pipeline/evaluation_config.h"

namespace frlq {

/// Version of result.json's layout; bumped on any change a reader could notice.
inline constexpr int kEvaluationResultSchemaVersion = 1;

struct EvaluatedDesign {
  std::string name;        ///< "pd" for the baseline, else the config's design name
  EvaluationDesign values;  ///< FRLQ weights (unused for the PD)
  DesignEvaluation evaluation;
  /// Gains in the filter form e = -[Kz Kx Kv][z; x] when the design has one first-order weight
  /// section and a two-state design model (frlq_synthesis.h); unset otherwise.
  std::optional<PaperGains> filter_form_gains;
  /// The PD baseline's search (method, termination, evaluations) when its gains were searched.
  std::optional<PdSearchResult> pd_search;
};

struct EvaluatedModel {
  std::string name;         ///< design_model | truth | truth_calibrated
  std::string description;
  StateSpace plant;
  /// lim s->0 of s * position/command: m/s per command unit.
  double velocity_constant_m_s_per_v = 0.0;
  std::vector<EvaluatedDesign> designs;  ///< the PD first, then the config's designs
};

enum class EvaluationRunStatus {
  kCompleted,         ///< every design evaluated (whether it meets the spec is per design)
  kEvaluationFailed,  ///< a synthesis failed or a loop is unstable somewhere
};
const char* ToString(EvaluationRunStatus status);

struct EvaluationOutcome {
  EvaluationRunStatus status = EvaluationRunStatus::kCompleted;
  std::string message;
  bool spec_met = false;  ///< every design (the PD too) meets the spec on every model
  std::vector<EvaluatedModel> models;
  std::vector<std::pair<std::string, std::vector<DesignEvaluation>>> table_designs;  ///< CSV
  std::vector<EvaluationDesign> table_design_values;
  /// Step plus the feedback disturbance on the truth model (empty without that test).
  Eigen::VectorXd disturbance_time_s;
  std::vector<std::pair<std::string, Eigen::VectorXd>> disturbance_position_counts;
  double counts_per_metre = 0.0;
  std::string design_model_name;

  /// result.json content without provenance.
  nlohmann::json ToJson(const EvaluationConfig& config) const;
  /// metrics.csv (units in every column).
  std::string MetricsCsv() const;
};

/// Where RunEvaluation is (EvaluationRunOptions::progress).
struct EvaluationProgress {
  /// "PD baseline", "design", "designs CSV" (one per evaluation; synthesis, simulation and
  /// margins of that design), or "disturbance simulation".
  std::string stage;
  std::string model;   ///< design_model | truth | truth_calibrated
  std::string design;  ///< the design evaluated next ("" for the disturbance simulation)
  int done = 0;        ///< design evaluations finished (every model: PD, designs, CSV rows)
  int total = 0;       ///< design evaluations of the whole run
};

struct EvaluationRunOptions {
  /// Called before each design evaluation and before the disturbance simulation, on the calling
  /// thread (no C callback in between: what it throws leaves RunEvaluation). May be empty.
  std::function<void(const EvaluationProgress&)> progress;
};

/// Runs the evaluation; `table_designs` are evaluated with fast metrics only (designs.csv).
/// Throws InputError for inputs the loader could not check (problem, design model, files).
EvaluationOutcome RunEvaluation(const EvaluationConfig& config,
                                const std::vector<EvaluationDesign>& table_designs = {},
                                const EvaluationRunOptions& run_options = {});

/// Writes config.output_directory atomically (ResultDirectory).
void WriteEvaluationResults(const EvaluationConfig& config, const EvaluationOutcome& outcome,
                            const Provenance& provenance);

/// A text template with placeholders {{/json/pointer}} or {{/json/pointer|digits}} replaced by
/// the value at that pointer of `data` (numbers with `digits` significant digits, default 4;
/// strings and booleans as text; null as "n/a"). Throws InputError naming `template_label` and
/// the placeholder when a pointer does not exist.
std::string FillTemplate(const std::string& text, const nlohmann::json& data,
                         const std::string& template_label);

}  // namespace frlq
