// Exact first derivatives of the FRLQ synthesis with respect to the weights: the weight
// realization, the augmented plant and cost, the Riccati gain (riccati_sensitivity.h) and the
// tracking controller (controller.h), chained.
//
//   FrlqSynthesis s = SynthesizeFrlq(model, weights);
//   FrlqWeights d_alpha = ZeroWeightDirection(weights);               // same structure, all 0
//   std::get<FirstOrderWeightSection>(d_alpha.input.sections[0]).alpha_s = 1.0;
//   std::vector<FrlqSynthesisDerivative> d = DifferentiateFrlqSynthesis(model, s, {d_alpha});
//   // d[0].dK = dK/dα, d[0].controller.dA ... = d(controller)/dα
//
// A direction is an FrlqWeights whose numbers are the derivatives of the weights' numbers along
// it (r, every section parameter, q, integral_weight): the same sections of the same kinds in
// the same order as the weights, and not validated (its entries may be 0 or negative). A
// direction with integral_weight != 0 at weights without integral action changes the structure
// (a new state) and is refused.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "control/augmentation.h"
#include "control/frequency_weight.h"
#include "control/frlq_synthesis.h"
#include "linear/state_space.h"

namespace frlq {

/// Derivative of a realization's matrices along one direction (shapes of A, B, C, D).
struct StateSpaceTangent {
  Eigen::MatrixXd dA, dB, dC, dD;
};

/// Derivative of InputWeight::Realization() along `direction` (see the header comment). Throws
/// ContractError when the direction's sections do not match the weight's or the weight is
/// invalid.
StateSpaceTangent InputWeightRealizationTangent(const InputWeight& weight,
                                                const InputWeight& direction);

/// Derivative of AugmentPlant(design_model, weights): the system matrices and the cost (the
/// design model is fixed, so only the weight blocks and q, q_i move).
struct AugmentedPlantTangent {
  Eigen::MatrixXd dA, dB, dQ, dR, dN;
};
AugmentedPlantTangent AugmentPlantTangent(const StateSpace& design_model,
                                          const FrlqWeights& weights,
                                          const FrlqWeights& direction);

/// The weights' structure with every number 0 (a direction to fill in).
FrlqWeights ZeroWeightDirection(const FrlqWeights& weights);

struct FrlqSynthesisDerivative {
  Eigen::MatrixXd dK;              ///< 1×na, of FrlqSynthesis::K
  StateSpaceTangent controller;    ///< of FrlqSynthesis::controller (continuous)
  double riccati_relative_residual = 0.0;  ///< of the differentiated CARE
};

/// Derivatives of a successful synthesis (synthesis.ok(); ContractError otherwise) along each
/// direction. Cost: one complex Schur form of the closed loop, then one Lyapunov solve per
/// direction.
std::vector<FrlqSynthesisDerivative> DifferentiateFrlqSynthesis(
    const StateSpace& design_model, const FrlqSynthesis& synthesis,
    const std::vector<FrlqWeights>& directions);

/// Derivative of MakeFrlqController(augmented, K) for a change (dAa, dBa) of the augmented
/// plant's weight blocks and dK of the gain.
StateSpaceTangent FrlqControllerTangent(const AugmentedPlant& augmented,
                                        const Eigen::Ref<const Eigen::MatrixXd>& K,
                                        const AugmentedPlantTangent& plant_tangent,
                                        const Eigen::Ref<const Eigen::MatrixXd>& dK);

}  // namespace frlq
