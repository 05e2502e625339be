// Tracking controllers as state-space objects.
//
// Why the weight state is inside the controller: the FRLQ law u = -K xa feeds back the weight
// state z, which is not a physical plant state; it is the state of W(s) driven by the command,
// so the controller must integrate z' = Aw z + Bw u itself, with u its own output. Substituting
// u = Kx d r - Kx x - Kz z - Ki ξ into z' gives the controller's A and B below.
//
// Reference handling (a decision the paper leaves implicit: its SIMULINK diagram feeds back the position
// error): the state error is x - d r where d is the rest state with unit output (A d = 0,
// C d = 1). For the paper's [position; velocity] model d = [1; 0], i.e. the position gain acts on
// x - r and the velocity gain on v. When the plant has no free integrator (no such d) the
// reference can only enter through the integrator, so integral action is then required.
#include "control/controller.h"

#include <cmath>
#include <sstream>

#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq {
Eigen::VectorXd RestStateWithUnitOutput(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                        const Eigen::Ref<const Eigen::MatrixXd>& C) {
  if (!(A.rows() == A.cols() && C.rows() == 1 && C.cols() == A.rows())) {
    throw ContractError("RestStateWithUnitOutput: A must be n x n and C 1 x n");
  }
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd M(n + 1, n);
  M.topRows(n) = A;
  M.bottomRows(1) = C;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 1);
  rhs(n) = 1.0;
  const Eigen::VectorXd d = M.completeOrthogonalDecomposition().solve(rhs);
  // Relative tolerance: the equations are exactly consistent for a plant with a free
  // integrator; 1e-8 leaves room for rounding in badly scaled A while rejecting a plant whose
  // slowest pole is merely small.
  constexpr double kConsistencyTolerance = 1e-8;
  const double scale = 1.0 + M.norm() * d.norm();
  if (!d.allFinite() || (M * d - rhs).norm() > kConsistencyTolerance * scale) {
    return Eigen::VectorXd();
  }
  return d;
}

namespace {

// RestStateWithUnitOutput (a complete orthogonal decomposition: 4 % of an FRLQ synthesis),
// memoized per thread on the exact values of A and C: every design of a tuning run has the same
// design model, so the same answer. A changed entry (or a NaN, which never compares equal)
// recomputes it; the value returned is the function's own, bit for bit.
Eigen::VectorXd CachedRestStateWithUnitOutput(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  thread_local Eigen::MatrixXd last_A, last_C;
  thread_local Eigen::VectorXd last_d;
  thread_local bool known = false;
  const bool same = known && last_A.rows() == A.rows() && last_A.cols() == A.cols() &&
                    last_C.rows() == C.rows() && last_C.cols() == C.cols() && last_A == A &&
                    last_C == C;
  if (!same) {
    last_d = RestStateWithUnitOutput(A, C);
    last_A = A;
    last_C = C;
    known = true;
  }
  return last_d;
}

std::vector<std::string> MeasurementNames(const AugmentedPlant& augmented) {
  const Eigen::Index n = augmented.num_plant_states;
  std::vector<std::string> names = {"reference_m"};
  if (n == 2) {
    names.push_back("position_m");
    names.push_back("velocity_m_s");
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      names.push_back("measured_" + augmented.system.state_names[augmented.plant_state_offset + i]);
    }
  }
  return names;
}

}  // namespace

StateSpace MakeFrlqController(const AugmentedPlant& augmented,
                              const Eigen::Ref<const Eigen::MatrixXd>& K) {
  const Eigen::Index n = augmented.num_plant_states;
  const Eigen::Index nw = augmented.num_weight_states;
  const Eigen::Index ni = augmented.num_integrator_states;
  const Eigen::Index na = augmented.num_states();
  if (!(n + nw + ni == na && augmented.weight_state_offset == n &&
        augmented.integrator_state_offset == n + nw)) {
    throw ContractError("MakeFrlqController: augmented plant offsets are inconsistent");
  }
  if (!(K.rows() == 1 && K.cols() == na)) {
    throw ContractError("MakeFrlqController: K must be 1x" + std::to_string(na) + ", is " +
                        std::to_string(K.rows()) + "x" + std::to_string(K.cols()));
  }
  if (!K.allFinite()) {
    throw ContractError("MakeFrlqController: K has non-finite entries");
  }

  const Eigen::MatrixXd A = augmented.system.A.topLeftCorner(n, n);
  const Eigen::MatrixXd C = augmented.system.C.block(0, 0, 1, n);
  const Eigen::MatrixXd Aw = augmented.system.A.block(n, n, nw, nw);
  const Eigen::MatrixXd Bw = augmented.system.B.middleRows(n, nw);
  const Eigen::MatrixXd Kx = K.leftCols(n);
  const Eigen::MatrixXd Kz = K.middleCols(n, nw);
  const Eigen::MatrixXd Ki = K.rightCols(ni);

  Eigen::VectorXd d = CachedRestStateWithUnitOutput(A, C);
  if (d.size() == 0) {
    if (!(ni == 1)) {
      throw ContractError(
          "MakeFrlqController: the design model has no rest state with unit output (A d = 0, "
          "C d = 1: no free integrator), so a reference can only be tracked with integral "
          "action (OutputWeight::integral_weight > 0)");
    }
    d = Eigen::VectorXd::Zero(n);
  }

  const Eigen::Index nc = nw + ni;
  StateSpace controller;
  controller.A = Eigen::MatrixXd::Zero(nc, nc);
  controller.B = Eigen::MatrixXd::Zero(nc, 1 + n);
  controller.C = Eigen::MatrixXd::Zero(1, nc);
  controller.D = Eigen::MatrixXd::Zero(1, 1 + n);
  // u = Cc xc + Dc [r; x]
  controller.C.leftCols(nw) = -Kz;
  controller.C.rightCols(ni) = -Ki;
  controller.D(0, 0) = (Kx * d)(0, 0);
  controller.D.rightCols(n) = -Kx;
  // z' = Aw z + Bw u
  controller.A.topRows(nw) = Bw * controller.C;
  controller.A.topLeftCorner(nw, nw) += Aw;
  controller.B.topRows(nw) = Bw * controller.D;
  // ξ' = C x - r
  if (ni == 1) {
    controller.B(nw, 0) = -1.0;
    controller.B.block(nw, 1, 1, n) = C;
  }
  controller.state_names.assign(augmented.system.state_names.begin() + n,
                                augmented.system.state_names.begin() + n + nw);
  if (ni == 1) controller.state_names.push_back("integral_of_position_error_m_s");
  controller.input_names = MeasurementNames(augmented);
  controller.output_names = {"command"};
  return controller;
}

bool PdGains::IsValid(std::string* error) const {
  std::ostringstream message;
  if (!std::isfinite(kp_per_m) || !(kp_per_m > 0.0)) {
    message << "kp_per_m = " << kp_per_m << ": must be finite and > 0";
  } else if (!std::isfinite(kd_per_m_s) || kd_per_m_s < 0.0) {
    message << "kd_per_m_s = " << kd_per_m_s << ": must be finite and >= 0";
  } else {
    return true;
  }
  if (error != nullptr) *error = message.str();
  return false;
}

StateSpace MakePdController(const PdGains& gains) {
  std::string error;
  if (!gains.IsValid(&error)) {
    throw ContractError("MakePdController: invalid gains: " + error);
  }
  StateSpace controller;
  controller.A = Eigen::MatrixXd::Zero(0, 0);
  controller.B = Eigen::MatrixXd::Zero(0, 3);
  controller.C = Eigen::MatrixXd::Zero(1, 0);
  controller.D.resize(1, 3);
  controller.D << gains.kp_per_m, -gains.kp_per_m, -gains.kd_per_m_s;
  controller.input_names = {"reference_m", "position_m", "velocity_m_s"};
  controller.output_names = {"command"};
  return controller;
}

StateSpace DiscretizeController(const StateSpace& controller, double rate_hz,
                                ControllerDiscretization method) {
  std::string error;
  if (!controller.IsValid(&error)) {
    throw ContractError("DiscretizeController: invalid controller: " + error);
  }
  if (controller.is_discrete()) {
    throw ContractError("DiscretizeController: the controller is already discrete");
  }
  if (!(std::isfinite(rate_hz) && rate_hz > 0.0)) {
    throw ContractError("DiscretizeController: rate_hz = " + std::to_string(rate_hz) +
                        ": must be finite and > 0");
  }
  const double sample_time_s = 1.0 / rate_hz;
  if (controller.num_states() == 0) {
    // A static gain is the same law at any rate (and under either method).
    StateSpace sampled = controller;
    sampled.sample_time_s = sample_time_s;
    return sampled;
  }
  switch (method) {
    case ControllerDiscretization::kZeroOrderHold:
      return DiscretizeZeroOrderHold(controller, sample_time_s);
    case ControllerDiscretization::kTustin:
      return DiscretizeTustin(controller, sample_time_s);
  }
  throw ContractError("DiscretizeController: unknown method");
}

}  // namespace frlq
