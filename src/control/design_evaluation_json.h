// The one JSON layout of a DesignEvaluation (schema "frlq.design_evaluation", docs/results.md),
// used by every result that contains evaluations: `frlq evaluate` (result.json), `frlq tune`
// (result.json evaluations), `frlq run` (run.json), and therefore by `frlq batch`, which
// addresses fields by JSON pointer. Every key carries its unit (_s, _m, _v, _deg, _db, _rad_s,
// _counts, _fraction); non-finite numbers and unset optionals are null.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "control/design_evaluator.h"
#include "control/margins.h"
#include "linear/step_metrics.h"

namespace frlq {

/// Version of the evaluation layout; bumped on any change a reader could notice.
inline constexpr int kDesignEvaluationSchemaVersion = 2;

/// A finite number, or null.
nlohmann::json JsonNumber(double value);
nlohmann::json ToJson(const StepMetrics& metrics);
nlohmann::json ToJson(const LoopMargins& margins);
/// schema, schema_version, status, spec_met, message, controller, stability, gains (gain_K;
/// pd_gains for a PD), step metrics, spec_check, disturbance responses (m and counts), margins,
/// closed-loop poles (re, im) when recorded. Time series are not included.
nlohmann::json ToJson(const DesignEvaluation& evaluation);
/// Worst case over evaluations of the headline metrics: settling_time_s (null when one did not
/// settle), overshoot_fraction, steady_state_error_m, peak_command_v,
/// feedback_disturbance_counts, forward_disturbance_counts, phase_margin_deg_min_over_models,
/// gain_margin_db_min_over_models, spec_met (all).
nlohmann::json WorstCaseJson(const std::vector<DesignEvaluation>& evaluations);

}  // namespace frlq
