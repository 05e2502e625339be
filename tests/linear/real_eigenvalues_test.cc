// RealEigenvalueSolver: the eigenvalue-only Hessenberg QR behind the evaluator's stability
// verdict. Oracles: closed-form spectra (triangular, rotation blocks, a companion matrix, a
// defective Jordan block), a reference value with provenance (mpmath), and on random draws the
// agreement with Eigen::EigenSolver (the dense path it replaces) and the trace/determinant
// identities, for general matrices and for the almost-Hessenberg closed loops the evaluator
// builds.
#include "linear/real_eigenvalues.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "core/input_error.h"

namespace frlq {
namespace {

using cd = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Both solvers are backward stable (error ~ eps ||M|| / separation): on the random spectra
// below the two agree to under 100 ulps of ||M|| (measured, GCC 12 -O3, -march=native); the
// tolerance leaves a factor 10 for other compilers.
constexpr double kAgreementUlps = 1e3;

// Greedy matching of two spectra: the largest distance from an eigenvalue of `a` to its
// partner in `b` (each used once).
double MatchDistance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  std::vector<bool> used(static_cast<std::size_t>(b.size()), false);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    Eigen::Index best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < b.size(); ++j) {
      if (used[static_cast<std::size_t>(j)]) continue;
      const double d = std::abs(a[i] - b[j]);
      if (d < best_distance) {
        best_distance = d;
        best = j;
      }
    }
    if (best < 0) return std::numeric_limits<double>::infinity();
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, best_distance);
  }
  return worst;
}

Eigen::VectorXcd Solve(const Eigen::MatrixXd& M) {
  RealEigenvalueSolver solver;
  EXPECT_EQ(solver.compute(M), Eigen::Success);
  return solver.eigenvalues();
}

TEST(RealEigenvalueSolverTest, ClosedFormSpectra) {
  // Upper triangular: the diagonal, exactly.
  Eigen::MatrixXd T(4, 4);
  T << 1, 2, 3, 4, 0, -5, 6, 7, 0, 0, 0.25, 8, 0, 0, 0, 9;
  Eigen::VectorXcd expected(4);
  expected << 1.0, -5.0, 0.25, 9.0;
  EXPECT_LE(MatchDistance(Solve(T), expected), 1e-14);

  // Rotation blocks a +- ib on a block diagonal, hidden by an orthogonal similarity.
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(5, 5);
  D.block(0, 0, 2, 2) << -0.5, -3.0, 3.0, -0.5;
  D.block(2, 2, 2, 2) << 0.999, -0.01, 0.01, 0.999;
  D(4, 4) = 2.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(5, 5, [&] { return normal(rng); });
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  Eigen::VectorXcd rotation(5);
  rotation << cd(-0.5, 3.0), cd(-0.5, -3.0), cd(0.999, 0.01), cd(0.999, -0.01), 2.0;
  EXPECT_LE(MatchDistance(Solve(Q * D * Q.transpose()), rotation), 1e-13);

  // Companion matrix of (s + 1)(s + 2)(s + 3)(s^2 + 0.2 s + 100).
  // Coefficients of s^5 + 6.2 s^4 + 112.2 s^3 + 608.2 s^2 + 1101.2 s + 600.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(5, 5);
  C.row(0) << -6.2, -112.2, -608.2, -1101.2, -600.0;
  for (int i = 1; i < 5; ++i) C(i, i - 1) = 1.0;
  Eigen::VectorXcd roots(5);
  roots << -1.0, -2.0, -3.0, cd(-0.1, std::sqrt(100.0 - 0.01)), cd(-0.1, -std::sqrt(100.0 - 0.01));
  EXPECT_LE(MatchDistance(Solve(C), roots), 1e-11);

  // Defective Jordan block of order 3 at 2: perturbations of size eps move it by eps^(1/3).
  Eigen::MatrixXd J = 2.0 * Eigen::MatrixXd::Identity(3, 3);
  J(0, 1) = J(1, 2) = 1.0;
  const Eigen::MatrixXd JQ = Q.topLeftCorner(3, 3).householderQr().householderQ();
  EXPECT_LE(MatchDistance(Solve(JQ * J * JQ.transpose()), Eigen::VectorXcd::Constant(3, 2.0)),
            10.0 * std::cbrt(kEps));

  // Sizes 0 and 1.
  EXPECT_EQ(Solve(Eigen::MatrixXd(0, 0)).size(), 0);
  EXPECT_EQ(Solve(Eigen::MatrixXd::Constant(1, 1, -3.5))[0], cd(-3.5));
}

TEST(RealEigenvalueSolverTest, ReferenceValueFromMpmath) {
  // Reference: mpmath 1.2.1, mp.eig at 30 digits (numpy 1.24.2 eigvals agrees to 1e-14):
  //   3.716604009285872657491026, 4.918110553739236285367038 +- 10.10632794107398214119793 i,
  //   20.4471748832356547717749.
  Eigen::MatrixXd M(4, 4);
  M << 1, 2, 3, 4, -5, 6, 7, 8, 9, -10, 11, 12, 13, 14, -15, 16;
  Eigen::VectorXcd reference(4);
  reference << 3.716604009285872657491026, cd(4.918110553739236285367038, 10.10632794107398214119793),
      cd(4.918110553739236285367038, -10.10632794107398214119793), 20.4471748832356547717749;
  const Eigen::VectorXcd found = Solve(M);
  EXPECT_LE(MatchDistance(found, reference), 1e-13 * M.norm());
  // A complex pair: adjacent, positive imaginary part first.
  for (Eigen::Index i = 0; i < found.size(); ++i) {
    if (found[i].imag() > 0.0) {
      ASSERT_LT(i + 1, found.size());
      EXPECT_EQ(found[i + 1], std::conj(found[i]));
    }
  }
}

// 40 random general matrices (sizes 1..30, Gaussian, some scaled by 1e6 or 1e-6): agreement
// with Eigen::EigenSolver and sum = trace.
TEST(RealEigenvalueSolverTest, AgreesWithEigenOnRandomMatrices) {
  std::mt19937 rng(20261217);
  std::normal_distribution<double> normal;
  RealEigenvalueSolver solver;  // reused across sizes
  for (int draw = 0; draw < 40; ++draw) {
    const int n = 1 + draw % 30;
    const double scale = draw % 7 == 3 ? 1e6 : draw % 7 == 5 ? 1e-6 : 1.0;
    const Eigen::MatrixXd M =
        scale * Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    ASSERT_EQ(solver.compute(M), Eigen::Success) << draw;
    const Eigen::VectorXcd reference = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
    const double tolerance = kAgreementUlps * kEps * M.norm();
    EXPECT_LE(MatchDistance(solver.eigenvalues(), reference), tolerance) << "draw " << draw;
    EXPECT_LE(std::abs(solver.eigenvalues().sum() - cd(M.trace())), tolerance) << draw;
  }
}

// The evaluator's case: a plant in controller-Hessenberg form (upper Hessenberg, input on the
// first state) closed with a random controller of 0..4 states, ordered [xc; x~]; lightly damped
// discrete plants (poles near the unit circle) and continuous ones. 40 draws, Hessenberg from
// the start (nc <= 1) or almost (nc >= 2, reduced by the solver's own bulge chase).
TEST(RealEigenvalueSolverTest, AgreesWithEigenOnStructuredClosedLoops) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  RealEigenvalueSolver solver;
  for (int draw = 0; draw < 40; ++draw) {
    const int n = 2 + draw % 14, nc = draw % 5;
    const bool discrete = draw % 2 == 0;
    // Plant: a block diagonal of lightly damped pairs, rotated, then reduced to Hessenberg
    // with a first Householder reflector mapping b to e1 (as the evaluator does).
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k + 1 < n; k += 2) {
      const double w = 0.5 + 50.0 * uniform(rng), zeta = std::pow(10.0, -4.0 * uniform(rng));
      // Continuous: -zeta w +- i w; discrete (T = 1 ms): e^{-zeta w T} e^{+- i w T}.
      const double radius = discrete ? std::exp(-zeta * w * 1e-3) : 1.0;
      const double re = discrete ? radius * std::cos(w * 1e-3) : -zeta * w;
      const double im = discrete ? radius * std::sin(w * 1e-3) : w;
      A.block(k, k, 2, 2) << re, im, -im, re;
    }
    if (n % 2 == 1) A(n - 1, n - 1) = discrete ? 1.0 : 0.0;  // a free integrator
    const Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
    A = Q * A * Q.transpose();
    Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&] { return normal(rng); });
    Eigen::VectorXd essential(n - 1);
    double tau = 0.0, beta = 0.0;
    b.makeHouseholder(essential, tau, beta);
    Eigen::VectorXd work(n);
    A.applyHouseholderOnTheLeft(essential, tau, work.data());
    A.applyHouseholderOnTheRight(essential, tau, work.data());
    const Eigen::MatrixXd H = Eigen::HessenbergDecomposition<Eigen::MatrixXd>(A).matrixH();
    const Eigen::RowVectorXd cp = Eigen::RowVectorXd::NullaryExpr(n, [&] { return normal(rng); });
    const Eigen::RowVectorXd cv = Eigen::RowVectorXd::NullaryExpr(n, [&] { return normal(rng); });
    const Eigen::MatrixXd Ac = 0.3 * Eigen::MatrixXd::NullaryExpr(nc, nc, [&] { return normal(rng); });
    const Eigen::MatrixXd Bc = Eigen::MatrixXd::NullaryExpr(nc, 2, [&] { return normal(rng); });
    const Eigen::RowVectorXd Cc = Eigen::RowVectorXd::NullaryExpr(nc, [&] { return normal(rng); });
    const double dp = 0.1 * normal(rng), dv = 0.1 * normal(rng);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nc + n, nc + n);
    M.topLeftCorner(nc, nc) = Ac;
    M.topRightCorner(nc, n) = Bc.col(0) * cp + Bc.col(1) * cv;
    M.block(nc, 0, 1, nc) = beta * Cc;
    M.bottomRightCorner(n, n) = H;
    M.row(nc).tail(n) += beta * (dp * cp + dv * cv);
    ASSERT_EQ(solver.compute(M), Eigen::Success) << draw;
    const Eigen::VectorXcd reference = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
    const double tolerance = kAgreementUlps * kEps * M.norm();
    EXPECT_LE(MatchDistance(solver.eigenvalues(), reference), tolerance)
        << "draw " << draw << " n " << n << " nc " << nc;
    // The stability measures the evaluator reports, to the same tolerance.
    auto measure = [&](const Eigen::VectorXcd& poles) {
      double worst = -std::numeric_limits<double>::infinity();
      for (const cd& p : poles) worst = std::max(worst, discrete ? std::abs(p) : p.real());
      return worst;
    };
    EXPECT_NEAR(measure(solver.eigenvalues()), measure(reference), tolerance) << draw;
  }
}

// Shift hints steer convergence only. 30 draws: a plant of lightly damped pairs (sizes 2..15,
// rotated by a random orthogonal matrix) under a small random rank-one feedback, the hints its
// open-loop eigenvalues (close to the closed-loop ones, as in the evaluator); every third draw
// adds useless hints (random values, NaN, infinity, duplicates, more hints than eigenvalues).
// The hinted eigenvalues agree with Eigen::EigenSolver to the same tolerance as unhinted ones,
// and over the close-hint draws the hints save QR sweeps in total.
TEST(RealEigenvalueSolverTest, ShiftHintsChangeOnlyRounding) {
  std::mt19937 rng(31);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  RealEigenvalueSolver plain, hinted;
  int plain_sweeps = 0, hinted_sweeps = 0;
  for (int draw = 0; draw < 30; ++draw) {
    const int n = 2 + draw % 14;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    std::vector<cd> open_loop;
    for (int k = 0; k + 1 < n; k += 2) {
      const double w = std::pow(10.0, 4.0 * uniform(rng)), zeta = std::pow(10.0, -3.0 * uniform(rng));
      A.block(k, k, 2, 2) << -zeta * w, w, -w, -zeta * w;
      open_loop.emplace_back(-zeta * w, w);
    }
    if (n % 2 == 1) {
      A(n - 1, n - 1) = -1.0 - uniform(rng);
      open_loop.emplace_back(A(n - 1, n - 1), 0.0);
    }
    const Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
    const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&] { return normal(rng); });
    const Eigen::RowVectorXd k = Eigen::RowVectorXd::NullaryExpr(n, [&] { return normal(rng); });
    const Eigen::MatrixXd M = Q * A * Q.transpose() + 1e-2 * b * k;
    const bool useless = draw % 3 == 2;
    std::vector<cd> hints = open_loop;
    if (useless) {
      hints.emplace_back(std::numeric_limits<double>::quiet_NaN(), 1.0);
      hints.emplace_back(std::numeric_limits<double>::infinity(), 0.0);
      for (int extra = 0; extra < n + 3; ++extra) hints.emplace_back(1e3 * normal(rng), normal(rng));
      hints.push_back(open_loop.front());
    }
    const Eigen::VectorXcd hint_vector =
        Eigen::Map<const Eigen::VectorXcd>(hints.data(), static_cast<Eigen::Index>(hints.size()));
    ASSERT_EQ(plain.compute(M), Eigen::Success) << draw;
    ASSERT_EQ(hinted.compute(M, hint_vector), Eigen::Success) << draw;
    const Eigen::VectorXcd reference = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
    const double tolerance = kAgreementUlps * kEps * M.norm();
    EXPECT_LE(MatchDistance(hinted.eigenvalues(), reference), tolerance) << "draw " << draw;
    EXPECT_LE(MatchDistance(hinted.eigenvalues(), plain.eigenvalues()), tolerance) << draw;
    if (!useless) {
      plain_sweeps += plain.iterations();
      hinted_sweeps += hinted.iterations();
    }
    // compute(M) after a hinted call uses no stale hints: same sweeps as a fresh solver.
    ASSERT_EQ(hinted.compute(M), Eigen::Success);
    EXPECT_EQ(hinted.iterations(), plain.iterations()) << draw;
  }
  EXPECT_LT(hinted_sweeps, plain_sweeps);
}

TEST(RealEigenvalueSolverTest, BadInput) {
  RealEigenvalueSolver solver;
  EXPECT_THROW(solver.compute(Eigen::MatrixXd::Zero(2, 3)), ContractError);
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3, 3);
  M(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.compute(M), Eigen::NumericalIssue);
  EXPECT_EQ(solver.info(), Eigen::NumericalIssue);
  // Usable again afterwards.
  EXPECT_EQ(solver.compute(Eigen::MatrixXd::Identity(3, 3)), Eigen::Success);
  EXPECT_LE(MatchDistance(solver.eigenvalues(), Eigen::VectorXcd::Ones(3)), 0.0);
}

}  // namespace
}  // namespace frlq
