// Augmented plant for FRLQ in the general (Q, R, N) form.
//
// Why the general form. The paper (eq. 7) inverts the first-order filter so that the weighted
// signal e becomes the plant's new input; that works only when W is biproper and minimum phase
// (W^{-1} proper and stable) and has to be redone by hand for every filter order. Instead we keep
// u as the input and let W run forward, e = Cw z + Dw u. Then
//   e² = z'Cw'Cw z + 2 z'Cw'Dw u + u'Dw'Dw u,
// so the cost ∫ e² + q y² + q_i ξ² is a standard LQ cost with a cross term:
//   Q = blkdiag(q C'C, Cw'Cw, q_i),  N = [0; Cw'Dw; 0],  R = Dw'Dw.
// R > 0 exactly when W is biproper (Dw != 0). The two formulations describe the same trajectories
// and the same cost (e and u are related by the invertible map u = (e - Cw z)/Dw, and the filter
// states by a fixed scaling), hence the same optimal u(xa); frlq_synthesis_test checks this.
// The minimum-phase requirement makes Aa - Ba R^{-1} N' (whose weight block is Aw - Bw Cw/Dw, the
// zeros of W) stable, which with a detectable (A, C) gives the stabilizing Riccati solution.
//
// The integrator state ξ' = C x adds integral action; in the regulator problem the reference is
// zero, and the tracking controller (controller.cc) integrates C x - r instead.
#include "control/augmentation.h"

#include <string>

#include "core/input_error.h"

namespace frlq {

AugmentedPlant AugmentPlant(const StateSpace& design_model, const FrlqWeights& weights) {
  std::string error;
  if (!design_model.IsValid(&error)) {
    throw ContractError("AugmentPlant: invalid design model: " + error);
  }
  if (design_model.is_discrete()) {
    throw ContractError("AugmentPlant: the design model must be continuous");
  }
  if (!(design_model.num_inputs() == 1 && design_model.num_outputs() == 1)) {
    throw ContractError("AugmentPlant: the design model must have one input and one output, has " +
                        std::to_string(design_model.num_inputs()) + " inputs and " +
                        std::to_string(design_model.num_outputs()) + " outputs");
  }
  if (!(design_model.D.cwiseAbs().maxCoeff() == 0.0)) {
    throw ContractError("AugmentPlant: the design model must be strictly proper (D = 0)");
  }
  if (!weights.IsValid(&error)) {
    throw ContractError("AugmentPlant: invalid weights: " + error);
  }

  const StateSpace weight = weights.input.Realization();
  const Eigen::Index n = design_model.num_states();
  const Eigen::Index nw = weight.num_states();
  const Eigen::Index ni = weights.output.has_integral_action() ? 1 : 0;
  const Eigen::Index na = n + nw + ni;

  AugmentedPlant result;
  result.plant_state_offset = 0;
  result.num_plant_states = n;
  result.weight_state_offset = n;
  result.num_weight_states = nw;
  result.integrator_state_offset = n + nw;
  result.num_integrator_states = ni;

  const auto& A = design_model.A;
  const auto& B = design_model.B;
  const auto& C = design_model.C;
  StateSpace& system = result.system;
  system.A = Eigen::MatrixXd::Zero(na, na);
  system.A.topLeftCorner(n, n) = A;
  system.A.block(n, n, nw, nw) = weight.A;
  if (ni == 1) system.A.block(n + nw, 0, 1, n) = C;
  system.B = Eigen::MatrixXd::Zero(na, 1);
  system.B.topRows(n) = B;
  system.B.middleRows(n, nw) = weight.B;
  // Outputs: y (position) and e (weighted command).
  system.C = Eigen::MatrixXd::Zero(2, na);
  system.C.block(0, 0, 1, n) = C;
  system.C.block(1, n, 1, nw) = weight.C;
  system.D = Eigen::MatrixXd::Zero(2, 1);
  system.D(1, 0) = weight.D(0, 0);

  for (Eigen::Index i = 0; i < n; ++i) {
    system.state_names.push_back(design_model.state_names.empty()
                                     ? "plant_state_" + std::to_string(i)
                                     : design_model.state_names[i]);
  }
  for (const auto& name : weight.state_names) system.state_names.push_back(name);
  if (ni == 1) system.state_names.push_back("integral_of_position_m_s");
  system.input_names = {design_model.input_names.empty() ? "command" : design_model.input_names[0]};
  system.output_names = {"position_m", "weighted_command"};

  const double q = weights.output.q;
  result.Q = Eigen::MatrixXd::Zero(na, na);
  result.Q.topLeftCorner(n, n) = q * C.transpose() * C;
  result.Q.block(n, n, nw, nw) = weight.C.transpose() * weight.C;
  if (ni == 1) result.Q(n + nw, n + nw) = weights.output.integral_weight;
  result.N = Eigen::MatrixXd::Zero(na, 1);
  result.N.middleRows(n, nw) = weight.C.transpose() * weight.D;
  result.R = weight.D.transpose() * weight.D;
  return result;
}

}  // namespace frlq
