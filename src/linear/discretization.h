// Exact zero-order-hold and Tustin discretization.
#pragma once

#include <Eigen/Dense>

#include "linear/state_space.h"

namespace frlq {

/// Matrix exponential e^M by scaling and squaring with a degree-13 Pade approximant
/// (Higham 2005), after diagonal balancing. Throws ContractError when M is not square or not
/// finite.
Eigen::MatrixXd MatrixExponential(const Eigen::Ref<const Eigen::MatrixXd>& M);

/// Exact ZOH: [Ad Bd; 0 I] = expm([A B; 0 0] T). C and D unchanged. Requires a continuous
/// system and T > 0 (ContractError otherwise). Names are kept.
StateSpace DiscretizeZeroOrderHold(const StateSpace& continuous, double sample_time_s);

/// Bilinear (Tustin) transform, optionally prewarped at prewarp_rad_s (0 = no prewarping).
StateSpace DiscretizeTustin(const StateSpace& continuous, double sample_time_s,
                            double prewarp_rad_s = 0.0);

}  // namespace frlq
