// JSON renderings of state spaces and optimization results, shared by `frlq tune`, the batch
// summaries (which address fields by JSON pointer) and the reports. Non-finite numbers become
// null (JSON has no NaN/inf), and optional values that are unset are null.
#pragma once

#include <nlohmann/json.hpp>

#include "control/design_evaluation_json.h"
#include "control/design_evaluator.h"
#include "linear/state_space.h"
#include "linear/step_metrics.h"
#include "tune/optimizer_summary.h"

namespace frlq {

// JsonNumber and ToJson of StepMetrics, LoopMargins and DesignEvaluation: the one evaluation
// layout, control/design_evaluation_json.h.
/// A, B, C, D as arrays of rows, names, sample time.
nlohmann::json ToJson(const StateSpace& system);
/// Termination, backend status, evaluations, best value, violation, time, per-start results.
nlohmann::json ToJson(const OptimizationSummary& summary);

}  // namespace frlq
