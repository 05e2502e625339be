// Augmentation of a design model with the FRLQ weight states (general form with cross term).
//
// Design model (SISO, continuous):  x' = A x + B u,  y = C x   (y: position, m).
// Input weight W (see frequency_weight.h) driven by u:  z' = Aw z + Bw u,  e = Cw z + Dw u.
// Optional integrator of the output:  ξ' = y = C x   (the regulator form; in the tracking
// controller ξ integrates y - y_ref).
//
// With xa = [x; z; ξ] the cost  ∫ e² + q y² + q_i ξ² dt  becomes  ∫ xa'Q xa + 2 xa'N u + u'R u dt:
//
//   Q = blkdiag(q C'C, Cw'Cw, q_i),   N = [0; Cw'Dw; 0],   R = Dw'Dw,
//   Aa = [A 0 0; 0 Aw 0; C 0 0],      Ba = [B; Bw; 0].
//
// This is equivalent to the paper's eq. (7) (filter inverted so e is the input) whenever W is
// biproper and minimum phase; see augmentation.cc for the derivation and frlq_synthesis.h for
// the mapping to the paper's gains.
#pragma once

#include <Eigen/Dense>

#include "control/frequency_weight.h"
#include "linear/state_space.h"

namespace frlq {

struct AugmentedPlant {
  /// x' = Aa xa + Ba u; outputs [y; e] (names "position_m", "weighted_command"). States named
  /// from the design model, then "weight_state_<k>", then "integral_of_position_m_s".
  StateSpace system;
  Eigen::MatrixXd Q;  ///< na×na symmetric positive semidefinite
  Eigen::MatrixXd R;  ///< 1×1, = Dw² > 0
  Eigen::MatrixXd N;  ///< na×1 cross term
  Eigen::Index plant_state_offset = 0;
  Eigen::Index num_plant_states = 0;
  Eigen::Index weight_state_offset = 0;
  Eigen::Index num_weight_states = 0;
  Eigen::Index integrator_state_offset = 0;
  Eigen::Index num_integrator_states = 0;  ///< 0 or 1

  Eigen::Index num_states() const { return system.num_states(); }
};

/// Builds the augmented plant and cost. Requires (ContractError otherwise, naming the problem):
/// design_model valid, continuous, one input, one output, D = 0; weights.IsValid().
AugmentedPlant AugmentPlant(const StateSpace& design_model, const FrlqWeights& weights);

}  // namespace frlq
