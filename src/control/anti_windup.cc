// Anti-windup laws (see the header for the three choices).
//
// Why back-calculation through Bw with gain 1 is the default gain: FRLQ penalizes the weighted
// command z = W(s) u; with the weight driven by the applied command the controller's states stay
// the weight of what the plant actually received, so after saturation ends the loop continues
// from a consistent state (the classical "conditioning" choice). A different gain trades
// recovery speed against the time the states are allowed to drift.
#include "control/anti_windup.h"

#include <cmath>

#include "core/input_error.h"

namespace frlq {

const char* ToString(AntiWindup anti_windup) {
  switch (anti_windup) {
    case AntiWindup::kNone:
      return "none";
    case AntiWindup::kClamping:
      return "clamping";
    case AntiWindup::kBackCalculation:
      return "back_calculation";
  }
  return "unknown";
}

std::optional<AntiWindup> ParseAntiWindup(const std::string& text) {
  for (AntiWindup a : {AntiWindup::kNone, AntiWindup::kClamping, AntiWindup::kBackCalculation}) {
    if (text == ToString(a)) return a;
  }
  return std::nullopt;
}

Eigen::VectorXd CommandInputVector(const StateSpace& controller) {
  std::string error;
  Require(controller.IsValid(&error), "CommandInputVector: invalid controller: " + error);
  Require(!controller.is_discrete(), "CommandInputVector: the controller must be continuous");
  Require(controller.num_outputs() == 1, "CommandInputVector: the controller must have one output");
  const Eigen::Index nc = controller.num_states();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nc);
  const Eigen::RowVectorXd d = controller.D.row(0);
  const double dd = d.squaredNorm();
  for (Eigen::Index i = 0; i < nc; ++i) {
    const bool weight = static_cast<std::size_t>(i) < controller.state_names.size()
                            ? controller.state_names[i].rfind("weight_state_", 0) == 0
                            : true;
    if (!weight) continue;
    const Eigen::RowVectorXd row = controller.B.row(i);
    if (row.norm() == 0.0) continue;
    Require(dd > 0.0, "CommandInputVector: weight state " + std::to_string(i) +
                          " is driven although the controller has no feedthrough D");
    b[i] = row.dot(d) / dd;
    Require((row - b[i] * d).norm() <= 1e-9 * row.norm(),
            "CommandInputVector: row " + std::to_string(i) +
                " of B is not proportional to D: the states are not driven by the command alone");
  }
  return b;
}

Eigen::VectorXd BackCalculationGain(const StateSpace& continuous_controller, double rate_hz,
                                    ControllerDiscretization method, double gain) {
  Require(std::isfinite(gain) && gain >= 0.0,
          "BackCalculationGain: gain = " + std::to_string(gain) + ": must be finite and >= 0");
  const Eigen::VectorXd b = CommandInputVector(continuous_controller);
  const Eigen::Index nc = continuous_controller.num_states();
  if (nc == 0) return Eigen::VectorXd();
  StateSpace extended = continuous_controller;
  const Eigen::Index m = continuous_controller.num_inputs();
  extended.B.conservativeResize(nc, m + 1);
  extended.B.col(m) = gain * b;
  extended.D.conservativeResize(1, m + 1);
  extended.D(0, m) = 0.0;
  extended.input_names.clear();
  const StateSpace sampled = DiscretizeController(extended, rate_hz, method);
  return sampled.B.col(m);
}

Eigen::VectorXd NextControllerState(const StateSpace& controller, AntiWindup anti_windup,
                                    const Eigen::Ref<const Eigen::VectorXd>& back_calculation_gain,
                                    const Eigen::Ref<const Eigen::VectorXd>& state,
                                    const Eigen::Ref<const Eigen::VectorXd>& inputs, double u,
                                    double limit) {
  Eigen::VectorXd next = controller.A * state + controller.B * inputs;
  const double u_sat = u > limit ? limit : (u < -limit ? -limit : u);
  if (u_sat == u) return next;
  switch (anti_windup) {
    case AntiWindup::kNone:
      break;
    case AntiWindup::kClamping:
      if ((controller.C.row(0).dot(next - state)) * u > 0.0) next = state;
      break;
    case AntiWindup::kBackCalculation:
      Require(back_calculation_gain.size() == state.size(),
              "NextControllerState: back_calculation_gain must have one entry per state");
      next += back_calculation_gain * (u_sat - u);
      break;
  }
  return next;
}

}  // namespace frlq
