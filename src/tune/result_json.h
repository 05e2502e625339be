// JSON renderings of evaluation and optimization results, shared by `frlq tune`, the batch
// summaries (which address fields by JSON pointer) and the reports. Non-finite numbers become
// null (JSON has no NaN/inf), and optional values that are unset are null.
#pragma once

#include <nlohmann/json.hpp>

#include "control/design_evaluator.h"
#include "linear/state_space.h"
#include "linear/step_metrics.h"
#include "tune/optimizer_summary.h"

namespace frlq {

/// A finite number, or null.
nlohmann::json JsonNumber(double value);
nlohmann::json ToJson(const StepMetrics& metrics);
nlohmann::json ToJson(const LoopMargins& margins);
/// Status, gains, step metrics, spec check, disturbance amplitudes (m and counts), margins,
/// closed-loop poles (re, im) when recorded. Time series are not included.
nlohmann::json ToJson(const DesignEvaluation& evaluation);
/// A, B, C, D as arrays of rows, names, sample time.
nlohmann::json ToJson(const StateSpace& system);
/// Termination, backend status, evaluations, best value, violation, time, per-start results.
nlohmann::json ToJson(const OptimizationSummary& summary);

}  // namespace frlq
