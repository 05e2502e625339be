// Anti-windup of a sampled tracking controller whose command is limited (|u| <= limit).
//
// The FRLQ weight states z are driven by the controller's own command, z' = Aw z + Bw u
// (control/controller.h). When the actuator saturates, the weight (and an integrator) keeps
// integrating a command that was never applied: windup. Three choices:
//
//   kNone              xc+ = Ac xc + Bc w                     (the linear law; only u is clipped)
//   kClamping          conditional integration: when u is beyond the limit and the update
//                      would move Cc xc further beyond it (Cc (xc+ - xc) · u > 0), the states
//                      are held (xc+ = xc); otherwise the linear update
//   kBackCalculation   xc+ = Ac xc + Bc w + L (u_sat - u), L = gain · (discrete Bw): the weight
//                      states see the applied command u_sat instead of u (gain 1: exactly the
//                      weight filter of the applied command, the meaning FRLQ gives z); the
//                      integral state, not driven by u, gets no correction
//
// With |u| within the limit all three are the linear law.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>

#include "control/controller.h"
#include "linear/state_space.h"

namespace frlq {

enum class AntiWindup { kNone, kClamping, kBackCalculation };

/// "none", "clamping", "back_calculation" (the config and CLI spelling).
const char* ToString(AntiWindup anti_windup);
/// Inverse of ToString; nullopt for anything else.
std::optional<AntiWindup> ParseAntiWindup(const std::string& text);

/// The column vector b with which the controller's command drives its states in continuous
/// time: rows of states named "weight_state_*" satisfy B_c,row = b_row · D_c (the FRLQ weight,
/// z' = Aw z + Bw u = Aw z + Bw (Cc xc + Dc w)); every other row (the integral of the position
/// error, not driven by u) gets 0. `continuous_controller`: [reference, position, velocity] -> u,
/// continuous. Returns a zero vector for a controller without weight states. Throws
/// ContractError when a weight row is not proportional to D_c (to 1e-9 relative), i.e. the
/// controller is not of the FRLQ form.
Eigen::VectorXd CommandInputVector(const StateSpace& continuous_controller);

/// The discrete back-calculation gain L (length = controller states) of the controller sampled
/// at rate_hz with `method`: the same discretization applied to the extra input (u_sat - u)
/// entering through CommandInputVector(continuous_controller) times `gain` (the extra input is
/// held over the period; for Tustin its feedthrough to u is dropped so the law stays explicit).
/// gain >= 0 (ContractError otherwise); gain 1 is the default choice (see the file comment).
Eigen::VectorXd BackCalculationGain(const StateSpace& continuous_controller, double rate_hz,
                                    ControllerDiscretization method, double gain = 1.0);

/// One controller update with the anti-windup law of the file comment, for a discrete
/// controller: returns the next state; `u` is the unclipped command Cc xc + Dc w and `limit`
/// the command limit (> 0, may be +inf). `back_calculation_gain` (empty or the state count) is
/// used by kBackCalculation.
Eigen::VectorXd NextControllerState(const StateSpace& controller, AntiWindup anti_windup,
                                    const Eigen::Ref<const Eigen::VectorXd>& back_calculation_gain,
                                    const Eigen::Ref<const Eigen::VectorXd>& state,
                                    const Eigen::Ref<const Eigen::VectorXd>& inputs, double u,
                                    double limit);

}  // namespace frlq
