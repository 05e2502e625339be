// Continuous-time algebraic Riccati equation with cross term (the LQR equation).
//
//   A'X + XA - (XB + N) R^{-1} (B'X + N') + Q = 0,   K = R^{-1}(B'X + N'),   u = -K x
//
// minimizes J = ∫ x'Qx + 2x'Nu + u'Ru dt for x' = Ax + Bu. Shapes: A n×n, B n×m, Q n×n symmetric,
// R m×m symmetric positive definite, N n×m. The solver follows Eigen's decomposition style:
//
//   ContinuousRiccatiSolver solver;
//   solver.compute(A, B, Q, R, N);
//   if (solver.info() != RiccatiStatus::kSuccess) { ...solver.message()... }
//   const RiccatiSolution& s = solver.solution();
//
// It never returns a matrix silently when there is no stabilizing solution: Hamiltonian
// eigenvalues on or near the imaginary axis, unstabilizable or undetectable modes, an indefinite
// Q - N R^{-1} N', or a residual that refinement cannot bring down all give a non-success status.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "core/input_error.h"  // ContractError (thrown by solution())

namespace frlq {

enum class RiccatiStatus {
  kSuccess,
  kInvalidInput,           ///< shapes, non-finite entries, R not symmetric positive definite
  kNoStabilizingSolution,  ///< Hamiltonian has eigenvalues on/near the imaginary axis, or the
                           ///< stable invariant subspace is not a graph (X1 singular)
  kNotConverged,           ///< residual above tolerance after refinement
};
const char* ToString(RiccatiStatus status);

struct RiccatiOptions {
  /// Hamiltonian eigenvalues with |Re λ| <= imaginary_axis_tolerance·max(1, |λ|) are treated as
  /// on the imaginary axis (no stabilizing solution). So are those with |Re λ| below
  /// 100·eps·||H~||_1 (H~ the scaled Hamiltonian), which no backward-stable eigensolver can tell
  /// from the axis. Closed-loop poles must satisfy Re p < -imaginary_axis_tolerance·max(1, |p|).
  /// Range (0, 1e-3]. Default 1e-10.
  double imaginary_axis_tolerance = 1e-10;
  /// Maximum Newton-Kleinman refinement steps after the Schur solution. >= 0. Default 10.
  int max_refinement_steps = 10;
  /// Required relative residual
  /// ||Res||_F / (||Q||_F + ||A'X||_F + ||XA||_F + ||(XB+N)R^-1(B'X+N')||_F).
  /// Range (0, 1). Default 1e-10.
  double relative_residual_tolerance = 1e-10;
  /// Apply symplectic diagonal scaling (balancing) to the Hamiltonian before the Schur step.
  bool scale_hamiltonian = true;
  /// Largest accepted condition-number estimate of U11, the top block of the (scaled) stable
  /// invariant subspace basis [U11; U21]. Above it the subspace is treated as not the graph of an
  /// X (unstabilizable mode, or X unbounded) -> kNoStabilizingSolution. cond(U11) is about
  /// sqrt(1 + ||X~||^2) for the scaled X~, so 1e12 accepts any X representable to ~4 digits.
  /// Range >= 1. Default 1e12.
  double max_subspace_condition = 1e12;
  /// A mode v of A - BR^-1N' with eigenvalue in the closed right half-plane (within
  /// imaginary_axis_tolerance) is undetectable when ||(Q - NR^-1N') v|| <= this times
  /// ||Q - NR^-1N'||_2 (v unit) -> kNoStabilizingSolution. Such a problem does have a stabilizing
  /// CARE solution, but it is not the LQ optimum (the unseen mode costs nothing uncontrolled), so
  /// it is refused by design. Range (0, 1). Default 1e-10.
  double detectability_tolerance = 1e-10;

  bool IsValid(std::string* error) const;
};

struct RiccatiSolution {
  Eigen::MatrixXd X;  ///< stabilizing solution, n×n symmetric positive semidefinite
  Eigen::MatrixXd K;  ///< optimal gain R^{-1}(B'X + N'), m×n
  Eigen::VectorXcd closed_loop_poles;  ///< eigenvalues of A - BK
  double residual_norm = 0.0;          ///< ||A'X + XA - (XB+N)R^{-1}(B'X+N') + Q||_F
  double relative_residual = 0.0;      ///< as in RiccatiOptions::relative_residual_tolerance
  int refinement_steps = 0;            ///< Newton-Kleinman steps taken
};

class ContinuousRiccatiSolver {
 public:
  explicit ContinuousRiccatiSolver(const RiccatiOptions& options = {});

  /// Solves; N may be an empty matrix (taken as zero). Returns *this.
  ContinuousRiccatiSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                                   const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                   const Eigen::Ref<const Eigen::MatrixXd>& R,
                                   const Eigen::Ref<const Eigen::MatrixXd>& N = Eigen::MatrixXd());

  RiccatiStatus info() const { return status_; }
  /// Human-readable reason for a non-success status (names the violated condition and values).
  const std::string& message() const { return message_; }
  /// The solution; throws ContractError unless info() == kSuccess.
  const RiccatiSolution& solution() const;

 private:
  RiccatiOptions options_;
  RiccatiStatus status_ = RiccatiStatus::kInvalidInput;
  std::string message_ = "compute() not called";
  RiccatiSolution solution_;
};

/// Drake-style convenience: the solution, or throws std::runtime_error with the solver's
/// message when the status is not kSuccess.
RiccatiSolution SolveContinuousRiccati(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N = Eigen::MatrixXd(),
    const RiccatiOptions& options = {});

}  // namespace frlq
