// Diagonal similarity balancing of a square matrix (Parlett & Reinsch 1969).
//
// Finds D = diag(d), every d_i an exact power of 2, such that A_b = D^{-1} A D has rows and
// columns of comparable 1-norm. Because the scalings are powers of 2 the transformation is exact
// in floating point: eigenvalues are unchanged and no rounding is introduced. Balancing reduces
// the norm that backward errors of eigenvalue, Hessenberg and linear-system computations scale
// with, which matters for stiff, badly scaled models (entries spanning 1e-6..1e10).
#pragma once

#include <Eigen/Dense>

namespace frlq {

struct BalancedMatrix {
  /// D^{-1} A D, same shape as A.
  Eigen::MatrixXd balanced;
  /// The diagonal of D (powers of 2; all ones when A is already balanced). A = D A_b D^{-1}.
  Eigen::VectorXd scaling;
};

/// Balances the square matrix A (no permutations). Throws ContractError when A is not square or
/// not finite.
BalancedMatrix BalanceMatrix(const Eigen::Ref<const Eigen::MatrixXd>& A);

}  // namespace frlq
