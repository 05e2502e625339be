// The `nonlinear_verification` section of a tuning result (result.json): the best design on
// every truth model through VerifyNonlinear (tune/nonlinear_verification.h) with the config's
// `nonlinear` settings.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "control/design_evaluator.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"

namespace frlq {

/// {"status": "spec_met" | "spec_not_met" | "failed", "spec_met_on_all_models", "anti_windup",
/// "models": [{"model", ...VerifyNonlinear}]}; null when config.nonlinear is not enabled.
/// `models` and `evaluations` pair up (the tuning outcome's). Throws InputError naming the
/// config's nonlinear.friction_between for a coordinate the problem does not have.
nlohmann::json NonlinearVerificationOfTuning(const TuningConfig& config,
                                             const std::vector<TruthModel>& models,
                                             const std::vector<DesignEvaluation>& evaluations);

}  // namespace frlq
