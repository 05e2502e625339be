// FRLQ and PD tracking controllers as state-space objects, continuous or sampled.
//
// Inputs [reference_m, position_m, velocity_m_s] (for an n-state design model with n != 2 the
// measured-state inputs are named after the design model's states), one output "command" (u).
//
// FRLQ (the weight/filter state lives inside the controller, driven by its own output u):
//   u  = -Kx (x - d_ref r) - Kz z - Ki ξ
//   z' = Aw z + Bw u                    (InputWeight::Realization())
//   ξ' = C x - r                        (only with integral action)
// where d_ref is the design-model state at rest with unit output (A d_ref = 0, C d_ref = 1;
// [1; 0] for position/velocity states), so for the 2-state model u = -Kx1 (x - r) - Kx2 v - ...
//
// PD baseline:  u = Kp (r - x) - Kd v  (no states).
#pragma once

#include <Eigen/Dense>
#include <string>

#include "control/augmentation.h"
#include "linear/state_space.h"

namespace frlq {

/// The rest state d of x' = A x + B u, y = C x with unit output and zero input: A d = 0, C d = 1
/// ([1; 0] for [position; velocity] states). Empty vector when none exists (no free integrator
/// in the plant). Shapes: A n×n, C 1×n (ContractError otherwise).
Eigen::VectorXd RestStateWithUnitOutput(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                        const Eigen::Ref<const Eigen::MatrixXd>& C);

/// Builds the continuous FRLQ tracking controller from an augmented plant and its gain
/// (u = -K xa). States "weight_state_<k>" then "integral_of_position_error_m_s". Throws
/// ContractError on shape mismatch or when the design model has no rest state with unit output
/// (no free integrator: A d = 0, C d = 1 has no solution).
StateSpace MakeFrlqController(const AugmentedPlant& augmented,
                              const Eigen::Ref<const Eigen::MatrixXd>& K);

struct PdGains {
  /// Proportional gain Kp in command units per m; > 0.
  double kp_per_m = 30.0;
  /// Derivative gain Kd in command units per (m/s); >= 0.
  double kd_per_m_s = 1.0;
  bool IsValid(std::string* error) const;
};

/// u = Kp (r - x) - Kd v: D = [Kp, -Kp, -Kd], no states. Throws ContractError when !IsValid.
StateSpace MakePdController(const PdGains& gains);

enum class ControllerDiscretization {
  kZeroOrderHold,  ///< exact ZOH of the controller's inputs (samples held between updates)
  kTustin,         ///< bilinear transform, no prewarping
};

/// Sampled controller at rate_hz (T = 1/rate_hz; a PMAC servo loop runs at 1-5 kHz). Names are
/// kept. Requires a continuous controller and 0 < rate_hz finite (ContractError otherwise).
StateSpace DiscretizeController(const StateSpace& controller, double rate_hz,
                                ControllerDiscretization method);

}  // namespace frlq
