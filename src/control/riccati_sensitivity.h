// First-order sensitivity of the stabilizing CARE solution and of the LQ gain to the data.
//
//   A'X + XA - (XB + N) R^{-1} (B'X + N') + Q = 0,   K = R^{-1}(B'X + N'),   A_c = A - BK.
//
// Differentiating along a direction (dA, dB, dQ, dR, dN) of the data gives one Lyapunov
// equation in the closed-loop matrix,
//
//   A_c' dX + dX A_c + M = 0,
//   M = dA'X + X dA - (X dB + dN) K - K'(dB'X + dN') + K' dR K + dQ,
//   dK = R^{-1} (dB'X + B'dX + dN' - dR K),
//
// which has a unique symmetric solution because A_c is Hurwitz (the stabilizing solution). The
// closed loop is factored once (complex Schur form) in the constructor; each direction then
// costs one triangular Lyapunov solve, O(n^3).
//
//   ContinuousRiccatiSensitivity sensitivity(A, B, R, solution.X, solution.K);
//   RiccatiDerivative d = sensitivity.Differentiate({.dQ = dQ});   // dX/dp, dK/dp
//
// Shapes: A n×n, B n×m, R m×m, X n×n, K m×n; a direction's matrices have the shapes of the data
// they perturb, or are empty (= zero). Throws ContractError on a shape mismatch or when A - BK
// is not Hurwitz (the Lyapunov operator would be singular or the solution not the stabilizing
// one's derivative).
//
// Only the continuous equation is provided: the FRLQ design (frlq_synthesis.h) solves the CARE
// for both controller implementations (the sampled-data controller is the continuous design
// discretized), so the DARE is not on the tuning path.
#pragma once

#include <Eigen/Dense>

namespace frlq {

/// A direction in the data of the CARE. Empty matrices stand for zero.
struct RiccatiDataDirection {
  Eigen::MatrixXd dA, dB, dQ, dR, dN;
};

struct RiccatiDerivative {
  Eigen::MatrixXd dX;  ///< n×n symmetric
  Eigen::MatrixXd dK;  ///< m×n
  /// ||A_c' dX + dX A_c + M||_F / max(||M||_F, tiny): the residual of the differentiated
  /// equation (rounding level, ~1e-15 for a well-separated closed loop).
  double relative_residual = 0.0;
};

class ContinuousRiccatiSensitivity {
 public:
  /// X, K: the stabilizing solution and gain (RiccatiSolution). Factors A - BK.
  ContinuousRiccatiSensitivity(const Eigen::Ref<const Eigen::MatrixXd>& A,
                               const Eigen::Ref<const Eigen::MatrixXd>& B,
                               const Eigen::Ref<const Eigen::MatrixXd>& R,
                               const Eigen::Ref<const Eigen::MatrixXd>& X,
                               const Eigen::Ref<const Eigen::MatrixXd>& K);

  /// dX and dK along one direction of the data.
  RiccatiDerivative Differentiate(const RiccatiDataDirection& direction) const;

  /// Solves A_c' Y + Y A_c + M = 0 for Y (M n×n; symmetric M gives symmetric Y).
  Eigen::MatrixXd SolveClosedLoopLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& M) const;

  const Eigen::MatrixXd& closed_loop() const { return closed_loop_; }

 private:
  Eigen::MatrixXd A_, B_, X_, K_, closed_loop_;
  Eigen::LLT<Eigen::MatrixXd> R_llt_;
  Eigen::MatrixXcd U_, T_;  // A_c = U T U*, T upper triangular
};

}  // namespace frlq
