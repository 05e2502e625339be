// Eigenvalues (only) of a small real square matrix, reusable and allocation-free after the first
// call at a given size: the stability verdict of every design evaluation.
//
//   RealEigenvalueSolver solver;                   // keep it (e.g. per thread) and reuse it
//   if (solver.compute(M) == Eigen::Success) use(solver.eigenvalues());
//
// Method: Householder reduction to upper Hessenberg form, skipping every column that already
// has zeros below its subdiagonal and acting only down to a column's last nonzero row (so a
// matrix assembled in Hessenberg form, e.g. a closed loop in controller-Hessenberg coordinates,
// costs nothing here and an almost-Hessenberg one little); then the Francis double-shift QR
// iteration (implicit, bulge chasing with 3x3 reflectors) applied to the ACTIVE window only,
// since no Schur form or Schur vectors are wanted (LAPACK's DLAHQR with WANTT = WANTZ = false
// does the same; Eigen's RealSchur always updates the whole matrix). Deflation by the
// Ahues-Tisseur criterion, exceptional shifts after 6 and 12 iterations without deflation,
// at most 30 max(10, n) iterations. Backward stable: the eigenvalues are exact for M + E with
// ||E|| of order eps ||M||, the same class of accuracy as Eigen::EigenSolver (neither balances).
//
// Contract: M square, finite (a non-finite entry gives Eigen::NumericalIssue, no eigenvalues).
// Eigenvalues are returned in no particular order; a complex pair appears as two adjacent
// entries, positive imaginary part first.
#pragma once

#include <Eigen/Dense>
#include <complex>

namespace frlq {

class RealEigenvalueSolver {
 public:
  RealEigenvalueSolver() = default;

  /// Eigenvalues of M (square). Returns info(): Eigen::Success, Eigen::NumericalIssue (a
  /// non-finite entry) or Eigen::NoConvergence (QR iteration limit; eigenvalues not valid).
  /// Throws ContractError when M is not square.
  Eigen::ComputationInfo compute(const Eigen::Ref<const Eigen::MatrixXd>& M);

  Eigen::ComputationInfo info() const { return info_; }
  /// Valid when info() == Eigen::Success; size M.rows().
  const Eigen::VectorXcd& eigenvalues() const { return eigenvalues_; }
  /// Francis double-shift sweeps of the last compute() (diagnostics and benchmarks).
  int iterations() const { return iterations_; }

 private:
  void ReduceToHessenberg();
  bool HessenbergQr();

  Eigen::MatrixXd H_;
  Eigen::VectorXcd eigenvalues_;
  Eigen::VectorXd reflector_;  // Householder vector of the reduction
  Eigen::ComputationInfo info_ = Eigen::InvalidInput;
  int iterations_ = 0;
};

}  // namespace frlq
