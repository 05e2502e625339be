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
#include <vector>

namespace frlq {

class RealEigenvalueSolver {
 public:
  RealEigenvalueSolver() = default;

  /// Eigenvalues of M (square). Returns info(): Eigen::Success, Eigen::NumericalIssue (a
  /// non-finite entry) or Eigen::NoConvergence (QR iteration limit; eigenvalues not valid).
  /// Throws ContractError when M is not square.
  Eigen::ComputationInfo compute(const Eigen::Ref<const Eigen::MatrixXd>& M);

  /// The same, with shift hints: approximations of some of M's eigenvalues (one entry per real
  /// eigenvalue or complex pair; the sign of the imaginary part is ignored), e.g. the open-loop
  /// poles of a plant whose closed loop barely moves most of them. The first QR sweep after each
  /// deflation uses, instead of the trailing 2x2 block's eigenvalues, the unused hint nearest
  /// to them (each hint once; a hint within 5 % of a deflated eigenvalue is dropped). Shifts
  /// only steer convergence: the result is backward stable whatever the hints (wrong or
  /// non-finite hints cost sweeps, never accuracy; non-finite ones are ignored), and agrees with
  /// compute(M) to rounding (RealEigenvalueSolverTest.ShiftHintsChangeOnlyRounding).
  Eigen::ComputationInfo compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                 const Eigen::Ref<const Eigen::VectorXcd>& shift_hints);

  Eigen::ComputationInfo info() const { return info_; }
  /// Valid when info() == Eigen::Success; size M.rows().
  const Eigen::VectorXcd& eigenvalues() const { return eigenvalues_; }
  /// Francis double-shift sweeps of the last compute() (diagnostics and benchmarks).
  int iterations() const { return iterations_; }

 private:
  Eigen::ComputationInfo Solve(const Eigen::Ref<const Eigen::MatrixXd>& M);
  void ReduceToHessenberg();
  bool HessenbergQr();

  Eigen::MatrixXd H_;
  Eigen::VectorXcd eigenvalues_;
  Eigen::VectorXd reflector_;  // Householder vector of the reduction
  std::vector<std::complex<double>> hints_;  // unused shift hints, imaginary parts >= 0
  Eigen::ComputationInfo info_ = Eigen::InvalidInput;
  int iterations_ = 0;
};

}  // namespace frlq
