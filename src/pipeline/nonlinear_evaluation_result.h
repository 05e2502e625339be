// Pieces of an evaluation result (`frlq evaluate`) beyond the linear evaluation: the nonlinear
// verification of every design on the truth models (the config's `nonlinear` section,
// tune/nonlinear_verification.h) and controller.json (what `frlq export` reads).
#pragma once

#include <nlohmann/json.hpp>

#include "pipeline/evaluation_config.h"
#include "pipeline/evaluation_run.h"

namespace frlq {

/// {"status", "spec_met_on_all_models", "anti_windup", "models": {truth | truth_calibrated:
/// {designs: {name: VerifyNonlinear}}}}; null without a `nonlinear` section. The design-model
/// plant is not verified (its states are not the network's, so friction has no place to act).
/// Throws InputError naming nonlinear.friction_between for coordinates the model lacks.
nlohmann::json NonlinearVerificationOfEvaluation(const EvaluationConfig& config,
                                                 const EvaluationOutcome& outcome);

/// controller.json of an evaluation: one entry per design {"design", "model", "continuous",
/// "sampled"} (the controllers are synthesized on the design model, the same on every model;
/// the first model's are written). "sampled" at the servo rate, or at the simulation sample
/// time for a continuous implementation.
nlohmann::json EvaluationControllersJson(const EvaluationConfig& config,
                                         const EvaluationOutcome& outcome);

}  // namespace frlq
