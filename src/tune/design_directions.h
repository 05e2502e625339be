// Derivatives of the design a DesignSpace maps an optimizer point to (design_space.h), with
// respect to each free optimizer coordinate: the directions along which the exact sensitivities
// (control/design_sensitivity.h) differentiate the evaluation.
//
//   std::vector<FrlqWeights> d = FrlqWeightDirections(space, x);   // d[j] = dW/dx_j
//
// Coordinate x_j in [0, 1] maps to the physical value v_j = lo (hi/lo)^x_j (log scale, dv/dx =
// v ln(hi/lo)) or lo + (hi - lo) x_j (linear, dv/dx = hi - lo); v_j enters the weights as in
// WeightsFromValues (β = α · beta_over_alpha, ζ_n = gain · ζ_d), differentiated by the product
// rule. Each direction has the weights' structure (frlq_sensitivity.h).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/frequency_weight.h"
#include "tune/design_space.h"

namespace frlq {

/// Empty when every free variable of the space has an exact derivative; otherwise the reason
/// (a free integral_weight: at 0 the augmented plant loses its integrator state, so the design
/// is not differentiable there).
std::string DesignDirectionsUnsupported(const DesignSpace& space);

/// d(weights)/dx_j for every free variable j (size num_free()). Requires an FRLQ space and
/// DesignDirectionsUnsupported(space) empty (ContractError otherwise).
std::vector<FrlqWeights> FrlqWeightDirections(const DesignSpace& space,
                                              const Eigen::Ref<const Eigen::VectorXd>& x);

/// d(kp, kd)/dx_j for every free variable j of a PD space.
std::vector<PdGains> PdGainDirections(const DesignSpace& space,
                                      const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace frlq
