#include "model/second_order_model.h"

#include <Eigen/Cholesky>

namespace frlq {

// State order x = [i; q_1; q_1'; q_2; q_2'; ...] (the paper's eq. (2) order for the shipped axis problem:
// current first, then each coordinate's position and velocity), so that
//   i'    = (-R i - Ke b' q' + g u) / L
//   q_k'' = row k of M^{-1} (-K q - C q' + Kt b i)        (or + b u for a force input).
StateSpace SecondOrderToStateSpace(const SecondOrderModel<double>& model) {
  const Eigen::Index n = model.num_coordinates();
  Require(model.M.rows() == n && model.M.cols() == n && model.C.rows() == n &&
              model.C.cols() == n && model.K.rows() == n && model.K.cols() == n &&
              model.b.size() == n,
          "SecondOrderToStateSpace: inconsistent M, C, K, b shapes");
  Require(model.output_position.cols() == n && model.output_velocity.cols() == n &&
              model.output_position.rows() == model.output_velocity.rows(),
          "SecondOrderToStateSpace: inconsistent output rows");
  const Eigen::LLT<Eigen::MatrixXd> llt(model.M);
  Require(llt.info() == Eigen::Success, "SecondOrderToStateSpace: M is not positive definite");
  const Eigen::MatrixXd MinvK = llt.solve(model.K);
  const Eigen::MatrixXd MinvC = llt.solve(model.C);
  const Eigen::VectorXd Minvb = llt.solve(model.b);

  const Eigen::Index offset = model.has_motor() ? 1 : 0;
  const Eigen::Index num_states = 2 * n + offset;
  const Eigen::Index p = model.num_outputs();
  StateSpace system;
  system.A = Eigen::MatrixXd::Zero(num_states, num_states);
  system.B = Eigen::MatrixXd::Zero(num_states, 1);
  system.C = Eigen::MatrixXd::Zero(p, num_states);
  system.D = Eigen::MatrixXd::Zero(p, 1);
  auto position = [offset](Eigen::Index k) { return offset + 2 * k; };
  auto velocity = [offset](Eigen::Index k) { return offset + 2 * k + 1; };
  for (Eigen::Index k = 0; k < n; ++k) {
    system.A(position(k), velocity(k)) = 1.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      system.A(velocity(k), position(j)) = -MinvK(k, j);
      system.A(velocity(k), velocity(j)) = -MinvC(k, j);
    }
  }
  if (model.has_motor()) {
    Require(model.inductance_h > 0.0 && model.resistance_ohm > 0.0,
            "SecondOrderToStateSpace: motor needs R > 0 and L > 0");
    const double L = model.inductance_h;
    system.A(0, 0) = -model.resistance_ohm / L;
    for (Eigen::Index j = 0; j < n; ++j) {
      system.A(0, velocity(j)) = -model.back_emf_v_s_rad * model.b(j) / L;
      system.A(velocity(j), 0) = model.torque_n_m_a * Minvb(j);
    }
    system.B(0, 0) = model.amplifier_gain / L;
    system.state_names.push_back(model.current_state_name);
  } else {
    for (Eigen::Index j = 0; j < n; ++j) system.B(velocity(j), 0) = Minvb(j);
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    system.state_names.push_back(model.position_state_names.size() == static_cast<std::size_t>(n)
                                     ? model.position_state_names[static_cast<std::size_t>(k)]
                                     : "q" + std::to_string(k));
    system.state_names.push_back(model.velocity_state_names.size() == static_cast<std::size_t>(n)
                                     ? model.velocity_state_names[static_cast<std::size_t>(k)]
                                     : "q" + std::to_string(k) + "_rate");
  }
  for (Eigen::Index r = 0; r < p; ++r) {
    for (Eigen::Index j = 0; j < n; ++j) {
      system.C(r, position(j)) = model.output_position(r, j);
      system.C(r, velocity(j)) = model.output_velocity(r, j);
    }
    system.output_names.push_back(model.output_names.size() == static_cast<std::size_t>(p)
                                      ? model.output_names[static_cast<std::size_t>(r)]
                                      : "y" + std::to_string(r));
  }
  system.input_names.push_back(model.input_name);
  return system;
}

}  // namespace frlq
