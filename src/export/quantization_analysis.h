// What coefficient quantization does to an exported controller: pole movement (modal
// realisation against the direct form at the same word length) and the closed-loop step
// recomputed with the quantized controller on the truth model(s).
#pragma once

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/closed_loop.h"
#include "export/c_code.h"
#include "export/controller_realization.h"
#include "linear/step_metrics.h"
#include "model/spec.h"

namespace frlq {

struct PoleMovement {
  Eigen::VectorXcd exact, quantized;  ///< discrete poles, paired (quantized[i] nearest exact[i])
  double max_abs_z = 0.0;             ///< max |Δz|
  /// max |Δ ln z| / T, rad/s: the movement of the equivalent continuous pole.
  double max_continuous_rad_s = 0.0;
  bool stable = true;  ///< every quantized pole inside the unit circle
};

/// Pairs `quantized` with `exact` greedily by distance. Both of the same length.
PoleMovement ComparePoles(const Eigen::VectorXcd& exact, const Eigen::VectorXcd& quantized,
                          double sample_time_s);

/// The direct-form comparison: the denominator 1 + a1 z^-1 + ... + an z^-n with its
/// coefficients quantized to `bits` (one binary point, largest |a_k| at full word length).
PoleMovement DirectFormPoleMovement(const ControllerRealization& realization, int bits);

/// Linear sampled-data step of a discrete controller on a continuous plant, metrics against
/// the spec's travel and band.
struct LoopStep {
  LoopStability stability = LoopStability::kUnstable;
  StepMetrics metrics;
  bool spec_met = false;  ///< settling, overshoot, steady-state error and command limit
  Eigen::VectorXd time_s, position_m, command;
  Eigen::MatrixXd controller_states;  ///< states × samples
};
/// Throws ContractError on inconsistent inputs. `command_limit` (+inf = none) only enters the
/// verdict.
LoopStep SimulateLoopStep(const StateSpace& plant, const StateSpace& controller,
                          const FeedbackSignals& signals, const Spec& spec, double horizon_s);

nlohmann::json ToJson(const PoleMovement& movement);
/// Step metrics and verdict (no series).
nlohmann::json ToJson(const LoopStep& step);

}  // namespace frlq
