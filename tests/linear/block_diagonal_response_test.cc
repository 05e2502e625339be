// BlockDiagonalFrequencyResponse: the O(n) modal evaluator behind margin refinement.
// Oracles: an analytic first- and second-order case, a dense complex solve C (sI - A)^{-1} b on
// random systems of many sizes (lightly damped, repeated and defective eigenvalues included),
// and the property that EvaluatePair gives exactly what two Evaluate calls give; the first and
// second derivatives against dense solves of -C (sI - A)^{-2} b and 2 C (sI - A)^{-3} b.
#include "linear/block_diagonal_response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <limits>
#include <random>

namespace frlq {
namespace {

using cd = std::complex<double>;

// Relative agreement with the dense solve (itself accurate to ~1e-13 here): the block form's
// coupling guard bounds cond(V) (max_coupling 1e4 per split), so a few digits may go.
constexpr double kDenseTolerance = 5e-9;  // worst measured 3.2e-10 (GCC 12 -O3, 40 systems)
constexpr double kPairTolerance = 8 * std::numeric_limits<double>::epsilon();

cd Dense(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::MatrixXd& C,
         Eigen::Index output, cd s) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - A.cast<cd>();
  const Eigen::VectorXcd x = M.fullPivLu().solve(b.cast<cd>());
  return (C.row(output).cast<cd>() * x)(0);
}

TEST(BlockDiagonalFrequencyResponseTest, FirstAndSecondOrderInClosedForm) {
  // 1/(s + 2) and the oscillator wn^2/(s^2 + 2 zeta wn s + wn^2), zeta = 0.01, wn = 30.
  Eigen::MatrixXd A(1, 1);
  A << -2.0;
  const BlockDiagonalFrequencyResponse first(A, Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Ones(1, 1),
                                             0.0);
  for (double w : {0.0, 0.5, 2.0, 100.0}) {
    EXPECT_NEAR(std::abs(first.Evaluate(w, 0) - 1.0 / cd(2.0, w)), 0.0, 1e-15);
  }
  const double zeta = 0.01, wn = 30.0;
  Eigen::MatrixXd A2(2, 2);
  A2 << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  Eigen::VectorXd b2(2);
  b2 << 0.0, wn * wn;
  Eigen::MatrixXd C2(2, 2);
  C2 << 1.0, 0.0, 0.0, 1.0;  // position, velocity
  const BlockDiagonalFrequencyResponse second(A2, b2, C2, 0.0);
  for (double w : {1.0, 29.0, 30.0, 31.0, 300.0}) {
    const cd s(0.0, w);
    const cd position = wn * wn / (s * s + 2.0 * zeta * wn * s + wn * wn);
    const auto pair = second.EvaluatePair(w, 0, 1);
    EXPECT_LE(std::abs(pair[0] - position), 1e-12 * std::abs(position)) << w;
    EXPECT_LE(std::abs(pair[1] - s * position), 1e-12 * std::abs(s * position)) << w;
  }
}

// A random test system of draw `draw`: sizes 1..24; eigenvalues random, lightly damped pairs
// (damping 1e-4), repeated real poles and a defective double pole (a rigid body without
// friction); discrete (sample time 1e-3) on odd draws.
struct RandomSystem {
  Eigen::MatrixXd A, C;
  Eigen::VectorXd b;
  bool discrete = false;
  double T = 1e-3;
};

RandomSystem MakeRandomSystem(std::mt19937& rng, int draw) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const bool discrete = draw % 2 == 1;
  const int n = 1 + draw % 24;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  int i = 0;
  while (i < n) {
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0 && i + 1 < n) {  // lightly damped pair at wn
      const double wn = std::pow(10.0, 2.0 * unit(rng) + 1.0), zeta = 1e-4;
      A(i, i + 1) = 1.0;
      A(i + 1, i) = -wn * wn;
      A(i + 1, i + 1) = -2.0 * zeta * wn;
      i += 2;
    } else if (kind == 1 && i + 1 < n) {  // defective double pole at 0 (rigid body)
      A(i, i + 1) = 1.0;
      i += 2;
    } else if (kind == 2 && i + 1 < n) {  // repeated real pole
      A(i, i) = A(i + 1, i + 1) = -5.0;
      i += 2;
    } else {
      A(i, i) = -std::pow(10.0, 2.0 * unit(rng));
      i += 1;
    }
  }
  // Mix the modes by a random well-conditioned similarity.
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) S(r, c) += 0.3 * unit(rng);
  }
  A = S * A * S.inverse();
  const double T = 1e-3;
  if (discrete) {
    // The bilinear map (I + A T/2)(I - A T/2)^{-1}: a discrete test plant with the same kinds
    // of eigenvalues inside the unit circle, without depending on frlq's discretization.
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    A = (I + 0.5 * T * A) * (I - 0.5 * T * A).inverse();
  }
  Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&] { return unit(rng); });
  Eigen::MatrixXd C = Eigen::MatrixXd::NullaryExpr(2, n, [&] { return unit(rng); });
  return {A, C, b, discrete, T};
}

// 20 random systems per mode (MakeRandomSystem).
TEST(BlockDiagonalFrequencyResponseTest, AgreesWithDenseSolveOnRandomSystems) {
  std::mt19937 rng(20261217);
  double worst = 0.0;
  for (int draw = 0; draw < 40; ++draw) {
    const RandomSystem system = MakeRandomSystem(rng, draw);
    const Eigen::MatrixXd& A = system.A;
    const Eigen::VectorXd& b = system.b;
    const Eigen::MatrixXd& C = system.C;
    const bool discrete = system.discrete;
    const double T = system.T;
    const int n = static_cast<int>(A.rows());
    const BlockDiagonalFrequencyResponse response(A, b, C, discrete ? T : 0.0);
    for (double w : {0.37, 3.1, 29.9, 310.0, 2900.0}) {
      const cd s = discrete ? std::polar(1.0, w * T) : cd(0.0, w);
      const auto pair = response.EvaluatePair(w, 0, 1);
      for (Eigen::Index o = 0; o < 2; ++o) {
        const cd reference = Dense(A, b, C, o, s);
        const cd single = response.Evaluate(w, o);
        // The pair is the same arithmetic as the single evaluation (up to how the compiler
        // contracts multiply-adds): equal to a few ulps.
        EXPECT_LE(std::abs(pair[static_cast<std::size_t>(o)] - single), kPairTolerance * std::abs(single))
            << "draw " << draw << " w " << w;
        const double scale = std::max(std::abs(reference), 1e-300);
        worst = std::max(worst, std::abs(single - reference) / scale);
        EXPECT_LE(std::abs(single - reference), kDenseTolerance * scale)
            << "draw " << draw << " (n " << n << (discrete ? ", discrete" : ", continuous")
            << ") w " << w << ": " << single << " vs " << reference;
      }
    }
  }
  std::printf("worst relative difference to the dense solve over 40 systems: %.2e\n", worst);
}

// EvaluatePairWithDerivativesAt against the dense solves of the derivatives of
// C (sI - A)^{-1} b: -C (sI - A)^{-2} b and 2 C (sI - A)^{-3} b (d/dz for the discrete ones), on
// the same 40 random systems (the values against C (sI - A)^{-1} b).
TEST(BlockDiagonalFrequencyResponseTest, DerivativesAgreeWithDenseSolveOnRandomSystems) {
  std::mt19937 rng(20261217);
  double worst = 0.0;
  for (int draw = 0; draw < 40; ++draw) {
    const RandomSystem system = MakeRandomSystem(rng, draw);
    const Eigen::Index n = system.A.rows();
    const BlockDiagonalFrequencyResponse response(system.A, system.b, system.C,
                                                  system.discrete ? system.T : 0.0);
    for (double w : {0.37, 3.1, 29.9, 310.0, 2900.0}) {
      const cd s = system.discrete ? std::polar(1.0, w * system.T) : cd(0.0, w);
      const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - system.A.cast<cd>();
      const Eigen::FullPivLU<Eigen::MatrixXcd> lu(M);
      const Eigen::VectorXcd x0 = lu.solve(system.b.cast<cd>());
      const Eigen::VectorXcd x1 = -lu.solve(x0);
      const Eigen::VectorXcd x2 = -2.0 * lu.solve(x1);
      const auto d = response.EvaluatePairWithDerivativesAt(s, 0, 1);
      for (Eigen::Index o = 0; o < 2; ++o) {
        const auto& out = d[static_cast<std::size_t>(o)];
        const Eigen::VectorXcd* reference[] = {&x0, &x1, &x2};
        for (int k = 0; k < 3; ++k) {
          const cd expected = (system.C.row(o).cast<cd>() * *reference[k])(0);
          const double scale = std::max(std::abs(expected), 1e-300);
          worst = std::max(worst, std::abs(out[static_cast<std::size_t>(k)] - expected) / scale);
          EXPECT_LE(std::abs(out[static_cast<std::size_t>(k)] - expected), kDenseTolerance * scale)
              << "draw " << draw << " (n " << n << ") w " << w << " derivative " << k;
        }
      }
    }
  }
  std::printf("worst relative difference of the derivatives to the dense solve: %.2e\n", worst);
}

}  // namespace
}  // namespace frlq
