// The at-a-glance spec table of a report: one row per design, one column per spec item, one
// cell per verdict (a pass/fail badge with the value beside it; the limit and the margin on
// hover). Built from the evaluation JSON (schema frlq.design_evaluation, docs/results.md), so
// that a report made from result folders (`frlq report`) and the report of `frlq run` state the
// verdicts result.json states: the badge is spec_check.<item>, never recomputed.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/spec.h"
#include "report/table.h"

namespace frlq {

struct SpecMatrixRow {
  std::string label;             ///< design (and model) the row is about
  nlohmann::json evaluation;     ///< a frlq.design_evaluation object
};

/// Column headers after "design" and "overall": the items of the matrix, in order.
/// "settling time", "overshoot", "steady-state error", "peak command", "phase margin",
/// "gain margin", then the informative "disk margin" and "feedback disturbance".
std::vector<std::string> SpecMatrixItems();

/// Rows x (design, overall, SpecMatrixItems()). A verdict cell is a green "✓ value unit" or red
/// "✗ value unit" badge (CSS class status-pass / status-fail); its hover text gives the verdict,
/// value, limit and margin (distance to the limit, positive
/// inside) when `spec` is known. An item the spec does not limit (no command limit, no margin
/// minimum) is an info cell; an evaluation that did not run (status synthesis_failed, ...)
/// gives a failed "overall" cell with its message and "-" elsewhere. `spec` absent: verdicts
/// and values only (the hover says the limit is unknown).
report::Table SpecMatrix(const std::vector<SpecMatrixRow>& rows, const std::optional<Spec>& spec,
                         const std::string& title);

}  // namespace frlq
