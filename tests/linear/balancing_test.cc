#include "linear/balancing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/input_error.h"

namespace frlq {
namespace {

double OneNorm(const Eigen::MatrixXd& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); }

// Exactness: the scalings are powers of 2, so D A_b D^{-1} reproduces A bit for bit.
TEST(BalanceMatrixTest, ScalingsArePowersOfTwoAndTransformIsExact) {
  std::srand(11);
  const Eigen::Vector4d s(1e-5, 1.0, 1e5, 1e3);
  const Eigen::MatrixXd A =
      s.asDiagonal() * Eigen::MatrixXd::Random(4, 4) * s.cwiseInverse().asDiagonal();
  const BalancedMatrix b = BalanceMatrix(A);
  for (Eigen::Index i = 0; i < 4; ++i) {
    int exponent = 0;
    EXPECT_EQ(std::frexp(b.scaling(i), &exponent), 0.5) << b.scaling(i);
  }
  const Eigen::MatrixXd back =
      b.scaling.asDiagonal() * b.balanced * b.scaling.cwiseInverse().asDiagonal();
  EXPECT_EQ(back, A);
  // The norm drops from ~1e10 to O(1): the badly scaled similarity is undone up to factors of 2.
  EXPECT_GT(OneNorm(A), 1e9);
  EXPECT_LT(OneNorm(b.balanced), 10.0);
}

// Property: after balancing, every row and column with nonzero off-diagonal part has comparable
// off-diagonal 1-norms (within the radix-2 granularity: a factor of 4 in the ratio, plus the
// 5 % acceptance threshold), and the eigenvalues are unchanged.
TEST(BalanceMatrixTest, RowAndColumnNormsAreComparableAndEigenvaluesKept) {
  Eigen::MatrixXd A(3, 3);
  A << 1, 1e6, 0, 1e-6, 2, 1e4, 3, 1e-4, -1;
  const BalancedMatrix b = BalanceMatrix(A);
  for (Eigen::Index i = 0; i < 3; ++i) {
    const double c = b.balanced.col(i).cwiseAbs().sum() - std::abs(b.balanced(i, i));
    const double r = b.balanced.row(i).cwiseAbs().sum() - std::abs(b.balanced(i, i));
    EXPECT_LT(std::max(c / r, r / c), 4.5) << "index " << i;
  }
  Eigen::VectorXcd ea = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  Eigen::VectorXcd eb = Eigen::EigenSolver<Eigen::MatrixXd>(b.balanced).eigenvalues();
  auto key = [](const std::complex<double>& z) { return z.real() * 1e3 + z.imag(); };
  std::sort(ea.data(), ea.data() + 3, [&](auto x, auto y) { return key(x) < key(y); });
  std::sort(eb.data(), eb.data() + 3, [&](auto x, auto y) { return key(x) < key(y); });
  // Eigenvalues of A are O(10) with ||A|| = 1e6: the unbalanced solve is accurate to ~1e-10.
  EXPECT_LT((ea - eb).norm(), 1e-8);
}

TEST(BalanceMatrixTest, ZeroRowsColumnsAndContract) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(0, 1) = 1e8;  // column 0 and row 2 are zero off the diagonal: those indices are skipped
  const BalancedMatrix b = BalanceMatrix(A);
  EXPECT_TRUE((b.scaling.array() > 0).all());
  EXPECT_EQ(b.scaling.asDiagonal() * b.balanced * b.scaling.cwiseInverse().asDiagonal(), A);
  EXPECT_EQ(BalanceMatrix(Eigen::MatrixXd(0, 0)).scaling.size(), 0);
  EXPECT_THROW(BalanceMatrix(Eigen::MatrixXd::Zero(2, 3)), ContractError);
  A(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(BalanceMatrix(A), ContractError);
}

}  // namespace
}  // namespace frlq
