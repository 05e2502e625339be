// Riccati sensitivity by one Lyapunov solve per direction.
//
// Derivation. With G(X) = (XB + N) R^{-1} (B'X + N') = K' R K, the derivative of G along the data
// direction is
//   dG = (dX B + X dB + dN) K + K' (B'dX + dB'X + dN') - K' dR K
// (d R^{-1} = -R^{-1} dR R^{-1}). Substituting into the derivative of the CARE and collecting the
// dX terms gives (A - BK)' dX + dX (A - BK) + M = 0 with M as in the header. The gain follows
// from R K = B'X + N': R dK + dR K = dB'X + B'dX + dN'.
//
// Lyapunov solve (Bartels-Stewart on the complex Schur form): with A_c = U T U* (A_c real, so
// A_c' = U T* U*) and Z = U* Y U the equation becomes T* Z + Z T = -U* M U; column j of Z solves
// the lower-triangular system (T* + T_jj I) z_j = -w_j - sum_{k<j} z_k T_kj. The diagonal
// conj(T_ii) + T_jj = conj(λ_i) + λ_j has real part < 0 for a Hurwitz A_c, so every system is
// nonsingular; its size relative to ||A_c|| is the separation that bounds the conditioning.
#include "control/riccati_sensitivity.h"

#include <string>

#include "core/input_error.h"

namespace frlq {
namespace {

Eigen::MatrixXd OrZero(const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols,
                       const char* name) {
  if (M.size() == 0) return Eigen::MatrixXd::Zero(rows, cols);
  Require(M.rows() == rows && M.cols() == cols,
          std::string("ContinuousRiccatiSensitivity: direction ") + name + " is " +
              std::to_string(M.rows()) + "x" + std::to_string(M.cols()) + ", expected " +
              std::to_string(rows) + "x" + std::to_string(cols));
  return M;
}

}  // namespace

ContinuousRiccatiSensitivity::ContinuousRiccatiSensitivity(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::Ref<const Eigen::MatrixXd>& X,
    const Eigen::Ref<const Eigen::MatrixXd>& K)
    : A_(A), B_(B), X_(X), K_(K) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Require(A.cols() == n && B.rows() == n && R.rows() == m && R.cols() == m && X.rows() == n &&
              X.cols() == n && K.rows() == m && K.cols() == n,
          "ContinuousRiccatiSensitivity: shapes must be A n×n, B n×m, R m×m, X n×n, K m×n");
  Require(A.allFinite() && B.allFinite() && R.allFinite() && X.allFinite() && K.allFinite(),
          "ContinuousRiccatiSensitivity: non-finite data");
  R_llt_.compute(R);
  Require(R_llt_.info() == Eigen::Success,
          "ContinuousRiccatiSensitivity: R is not symmetric positive definite");
  closed_loop_ = A - B * K;
  if (n == 0) return;
  const Eigen::ComplexSchur<Eigen::MatrixXcd> schur(closed_loop_.cast<std::complex<double>>());
  Require(schur.info() == Eigen::Success,
          "ContinuousRiccatiSensitivity: the Schur decomposition of A - BK did not converge");
  U_ = schur.matrixU();
  T_ = schur.matrixT();
  for (Eigen::Index i = 0; i < n; ++i) {
    Require(T_(i, i).real() < 0.0,
            "ContinuousRiccatiSensitivity: A - BK is not Hurwitz (eigenvalue with real part " +
                std::to_string(T_(i, i).real()) + ")");
  }
}

Eigen::MatrixXd ContinuousRiccatiSensitivity::SolveClosedLoopLyapunov(
    const Eigen::Ref<const Eigen::MatrixXd>& M) const {
  const Eigen::Index n = closed_loop_.rows();
  Require(M.rows() == n && M.cols() == n,
          "ContinuousRiccatiSensitivity::SolveClosedLoopLyapunov: M must be n×n");
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const Eigen::MatrixXcd W = U_.adjoint() * M.cast<std::complex<double>>() * U_;
  const Eigen::MatrixXcd Tstar = T_.adjoint();  // lower triangular
  Eigen::MatrixXcd Z(n, n);
  Eigen::MatrixXcd system(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = -W.col(j);
    if (j > 0) rhs.noalias() -= Z.leftCols(j) * T_.col(j).head(j);
    system = Tstar;
    system.diagonal().array() += T_(j, j);
    Z.col(j) = system.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Eigen::MatrixXd Y = (U_ * Z * U_.adjoint()).real();
  return 0.5 * (Y + Y.transpose());
}

RiccatiDerivative ContinuousRiccatiSensitivity::Differentiate(
    const RiccatiDataDirection& direction) const {
  const Eigen::Index n = A_.rows(), m = B_.cols();
  const Eigen::MatrixXd dA = OrZero(direction.dA, n, n, "dA");
  const Eigen::MatrixXd dB = OrZero(direction.dB, n, m, "dB");
  const Eigen::MatrixXd dQ = OrZero(direction.dQ, n, n, "dQ");
  const Eigen::MatrixXd dR = OrZero(direction.dR, m, m, "dR");
  const Eigen::MatrixXd dN = OrZero(direction.dN, n, m, "dN");
  const Eigen::MatrixXd XdB_dN = X_ * dB + dN;  // n×m
  Eigen::MatrixXd M = dA.transpose() * X_ + X_ * dA - XdB_dN * K_ - K_.transpose() *
                      XdB_dN.transpose() + K_.transpose() * dR * K_ + dQ;
  M = 0.5 * (M + M.transpose());
  RiccatiDerivative out;
  out.dX = SolveClosedLoopLyapunov(M);
  out.dK = R_llt_.solve(XdB_dN.transpose() + B_.transpose() * out.dX - dR * K_);
  const Eigen::MatrixXd residual =
      closed_loop_.transpose() * out.dX + out.dX * closed_loop_ + M;
  out.relative_residual = residual.norm() / std::max(M.norm(), 1e-300);
  return out;
}

}  // namespace frlq
