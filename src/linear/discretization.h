// Exact zero-order-hold and Tustin discretization.
#pragma once

#include <Eigen/Dense>

#include "linear/state_space.h"

namespace frlq {

/// Matrix exponential e^M by scaling and squaring with a degree-13 Pade approximant
/// (Higham 2005; degrees 3, 5, 7, 9 without scaling when ||M||_1 is small enough), after
/// diagonal balancing by powers of 2 (used only when it reduces ||M||_1). Throws ContractError
/// when M is not square or not finite.
Eigen::MatrixXd MatrixExponential(const Eigen::Ref<const Eigen::MatrixXd>& M);

/// Exact ZOH: [Ad Bd; 0 I] = expm([A B; 0 0] T). C and D unchanged. Requires a continuous
/// system and T > 0 (ContractError otherwise). Names are kept.
StateSpace DiscretizeZeroOrderHold(const StateSpace& continuous, double sample_time_s);

/// Bilinear (Tustin) transform, optionally prewarped at prewarp_rad_s (0 = no prewarping; else
/// 0 < prewarp_rad_s < pi / sample_time_s), so that the discrete response equals the continuous
/// one exactly at prewarp_rad_s. Throws ContractError for a discrete input, a bad period or
/// prewarp frequency, or when I - (T/2) A is singular.
StateSpace DiscretizeTustin(const StateSpace& continuous, double sample_time_s,
                            double prewarp_rad_s = 0.0);

}  // namespace frlq
