#include "linear/balancing.h"

#include <cmath>

#include "core/input_error.h"

namespace frlq {

// Parlett-Reinsch iteration (as in EISPACK balanc / Numerical Recipes balanc, without the
// permutation step): for each index i compare the off-diagonal 1-norms c (column i) and r (row
// i). Multiplying column i by f and row i by 1/f changes them to c*f and r/f; f is chosen as the
// power of 2 that brings c*f closest to r/f, and is applied only when it reduces c + r by more than
// 5 %, which guarantees termination. Sweeps repeat until no index changes.
BalancedMatrix BalanceMatrix(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  Require(A.rows() == A.cols(), "BalanceMatrix: A must be square, got " + std::to_string(A.rows()) +
                                    "x" + std::to_string(A.cols()));
  Require(A.allFinite(), "BalanceMatrix: A has non-finite entries");
  const Eigen::Index n = A.rows();
  BalancedMatrix result{A, Eigen::VectorXd::Ones(n)};
  Eigen::MatrixXd& M = result.balanced;
  constexpr double kRadix = 2.0;
  constexpr double kRadixSquared = kRadix * kRadix;
  // Each sweep can only change a scaling by a bounded power of 2 per useful step; 200 sweeps is
  // far beyond what any practical matrix needs and only guards against pathological cycling.
  constexpr int kMaxSweeps = 200;
  bool converged = false;
  for (int sweep = 0; sweep < kMaxSweeps && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = M.col(i).cwiseAbs().sum() - std::abs(M(i, i));
      double r = M.row(i).cwiseAbs().sum() - std::abs(M(i, i));
      if (c == 0.0 || r == 0.0) continue;
      const double s = c + r;
      double f = 1.0;
      double g = r / kRadix;
      while (c < g && f < 1e150) {
        f *= kRadix;
        c *= kRadixSquared;
      }
      g = r * kRadix;
      while (c > g && f > 1e-150) {
        f /= kRadix;
        c /= kRadixSquared;
      }
      if ((c + r) / f < 0.95 * s) {
        converged = false;
        result.scaling(i) *= f;
        M.row(i) /= f;
        M.col(i) *= f;
      }
    }
  }
  return result;
}

}  // namespace frlq
