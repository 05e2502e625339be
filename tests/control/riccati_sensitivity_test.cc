// Tests of the CARE sensitivity (src/control/riccati_sensitivity.h).
//
// Oracles: the closed form of the scalar equation (dX/dq, dX/da, dX/dr, dK/dq); central finite
// differences of the Riccati solver itself on 20 seeded random stabilizable systems (with and
// without cross term), in every data matrix at once, at three step sizes; the residual of the
// differentiated equation; symmetry of dX.
#include "control/riccati_sensitivity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "control/riccati.h"
#include "core/input_error.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;

// Closed form against the sensitivity: both are exact formulas evaluated in double, so they agree
// to a few ulps times the (small) condition of the scalar problems.
constexpr double kAnalyticTolerance = 1e-12;
// Central differences of the solver at step h along a direction scaled to the data: truncation
// O(h^2) times the third derivative plus the solver's rounding (relative residual ~1e-14) over h.
// Over h in {1e-3, ..., 1e-7} the best step must agree to 1e-7 relative (the measured worst over
// the 20 systems is 1.9e-8); the error is truncation-dominated at the large steps (draw 8, a
// nearly unstabilizable 5-state system, has 2.7e-2 at h = 1e-3 falling as h^2 to 2.7e-6 at
// 1e-5), so only the best step is asserted, and that the error falls by at least 50x from
// h = 1e-3 to 1e-4 wherever it is above 1e-6 (second order: 100x), i.e. the difference converges
// to the exact derivative.
constexpr double kBestStepTolerance = 1e-7;
constexpr double kConvergenceFactor = 50.0;
// The differentiated equation is solved by a backward-stable triangular solve: its residual is at
// rounding level relative to M.
constexpr double kResidualTolerance = 1e-11;

double RelativeError(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

TEST(RiccatiSensitivityTest, ScalarClosedForm) {
  // a x 2 - x^2 b^2 / r + q = 0  =>  x = r (a + s) / b^2, s = sqrt(a^2 + b^2 q / r);
  // dx/dq = 1/(2 s), dx/da = r (1 + a/s) / b^2, dx/dr = (a + s)/b^2 - q/(2 s r) ... (below),
  // K = b x / r.
  for (const double a : {-3.0, -0.5, 0.0, 0.7, 4.0}) {
    const double b = 1.7, q = 2.5, r = 0.8;
    const double s = std::sqrt(a * a + b * b * q / r);
    const double x = r * (a + s) / (b * b);
    const RiccatiSolution solution =
        SolveContinuousRiccati(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b),
                               MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, r));
    ASSERT_NEAR(solution.X(0, 0), x, 1e-12 * x);
    const ContinuousRiccatiSensitivity sensitivity(
        MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Constant(1, 1, r),
        solution.X, solution.K);
    const RiccatiDerivative dq = sensitivity.Differentiate({.dQ = MatrixXd::Constant(1, 1, 1.0)});
    const double dx_dq = 1.0 / (2.0 * s);
    EXPECT_NEAR(dq.dX(0, 0), dx_dq, kAnalyticTolerance * std::abs(dx_dq)) << "a = " << a;
    EXPECT_NEAR(dq.dK(0, 0), b / r * dx_dq, kAnalyticTolerance * std::abs(b / r * dx_dq));
    const RiccatiDerivative da = sensitivity.Differentiate({.dA = MatrixXd::Constant(1, 1, 1.0)});
    const double dx_da = r * (1.0 + a / s) / (b * b);
    EXPECT_NEAR(da.dX(0, 0), dx_da, kAnalyticTolerance * std::max(1.0, std::abs(dx_da)));
    // d/dr of r (a + s)/b^2 with ds/dr = -b^2 q / (2 s r^2).
    const RiccatiDerivative dr = sensitivity.Differentiate({.dR = MatrixXd::Constant(1, 1, 1.0)});
    const double dx_dr = (a + s) / (b * b) - q / (2.0 * s * r);
    EXPECT_NEAR(dr.dX(0, 0), dx_dr, kAnalyticTolerance * std::max(1.0, std::abs(dx_dr)));
    // K = b x / r: dK/dr = b (dx/dr) / r - b x / r^2.
    EXPECT_NEAR(dr.dK(0, 0), b * dx_dr / r - b * x / (r * r),
                kAnalyticTolerance * std::max(1.0, std::abs(b * x / (r * r))));
  }
}

struct RandomCare {
  MatrixXd A, B, Q, R, N;
};

RandomCare DrawCare(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> size(2, 5), inputs(1, 2), coin(0, 1);
  const int n = size(rng), m = inputs(rng);
  const auto random = [&](int r, int c) {
    MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = normal(rng);
    return M;
  };
  RandomCare care;
  care.A = random(n, n);  // generically unstable and, with random B, controllable
  care.B = random(n, m);
  const MatrixXd C = random(n, n);
  const MatrixXd L = random(m, m);
  care.R = L * L.transpose() + MatrixXd::Identity(m, m);
  care.Q = C.transpose() * C + 0.1 * MatrixXd::Identity(n, n);
  care.N = MatrixXd::Zero(n, m);
  if (coin(rng) == 1) {
    // Cross term with Q - N R^-1 N' = the Q above (positive definite).
    care.N = 0.5 * random(n, m);
    care.Q += care.N * care.R.llt().solve(care.N.transpose());
  }
  return care;
}

MatrixXd Symmetric(const MatrixXd& M) { return 0.5 * (M + M.transpose()); }

TEST(RiccatiSensitivityTest, AgreesWithCentralDifferencesOnRandomSystems) {
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> normal(0.0, 1.0);
  double worst_best = 0.0;
  for (int draw = 0; draw < 20; ++draw) {
    const RandomCare care = DrawCare(rng);
    const Eigen::Index n = care.A.rows(), m = care.B.cols();
    const RiccatiSolution solution = SolveContinuousRiccati(care.A, care.B, care.Q, care.R, care.N);
    const ContinuousRiccatiSensitivity sensitivity(care.A, care.B, care.R, solution.X, solution.K);
    // One direction in all data at once (scaled to the data so that the relative step means the
    // same for every matrix).
    const auto direction_like = [&](const MatrixXd& M) -> MatrixXd {  // not an expression of the local D
      MatrixXd D(M.rows(), M.cols());
      for (Eigen::Index i = 0; i < D.size(); ++i) D(i) = normal(rng);
      return D * (M.norm() / std::max(D.norm(), 1e-300));
    };
    RiccatiDataDirection direction;
    direction.dA = direction_like(care.A);
    direction.dB = direction_like(care.B);
    direction.dQ = Symmetric(direction_like(care.Q));
    direction.dR = Symmetric(direction_like(care.R)) * 0.2;  // keeps R + h dR definite
    direction.dN = care.N.norm() > 0.0 ? MatrixXd(direction_like(care.N)) : MatrixXd(MatrixXd::Zero(n, m));
    // Q - N R^-1 N' stays definite for the small steps below (it is >= 0.1 I).
    const RiccatiDerivative d = sensitivity.Differentiate(direction);
    EXPECT_LT(d.relative_residual, kResidualTolerance) << "draw " << draw;
    EXPECT_LT(RelativeError(d.dX, d.dX.transpose()), 1e-14) << "draw " << draw;

    double best_x = 1.0, best_k = 1.0;
    std::vector<double> errors;
    for (const double h : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
      const auto solve = [&](double t) {
        return SolveContinuousRiccati(care.A + t * direction.dA, care.B + t * direction.dB,
                                      care.Q + t * direction.dQ, care.R + t * direction.dR,
                                      care.N + t * direction.dN);
      };
      const RiccatiSolution plus = solve(h), minus = solve(-h);
      const MatrixXd fd_x = (plus.X - minus.X) / (2.0 * h);
      const MatrixXd fd_k = (plus.K - minus.K) / (2.0 * h);
      const double ex = RelativeError(d.dX, fd_x), ek = RelativeError(d.dK, fd_k);
      errors.push_back(std::max(ex, ek));
      best_x = std::min(best_x, ex);
      best_k = std::min(best_k, ek);
    }
    if (errors[0] > 1e-6) {
      EXPECT_GT(errors[0] / errors[1], kConvergenceFactor) << "draw " << draw;
    }
    worst_best = std::max({worst_best, best_x, best_k});
    EXPECT_LT(best_x, kBestStepTolerance) << "draw " << draw << " n " << n << " m " << m;
    EXPECT_LT(best_k, kBestStepTolerance) << "draw " << draw << " n " << n << " m " << m;
  }
  std::printf("Riccati sensitivity vs central differences: worst best-step error %.2e\n",
              worst_best);
}

TEST(RiccatiSensitivityTest, LyapunovSolveIsExactOnKnownSolution) {
  // Pick Y, form M = -(A_c' Y + Y A_c), solve back: a property that does not use the Riccati
  // equation at all.
  std::mt19937_64 rng(7);
  for (int draw = 0; draw < 20; ++draw) {
    const RandomCare care = DrawCare(rng);
    const RiccatiSolution solution = SolveContinuousRiccati(care.A, care.B, care.Q, care.R, care.N);
    const ContinuousRiccatiSensitivity sensitivity(care.A, care.B, care.R, solution.X, solution.K);
    const MatrixXd Y = Symmetric(MatrixXd::Random(care.A.rows(), care.A.rows()));
    const MatrixXd& Ac = sensitivity.closed_loop();
    const MatrixXd M = -(Ac.transpose() * Y + Y * Ac);
    const MatrixXd solved = sensitivity.SolveClosedLoopLyapunov(M);
    // Backward stable: residual at rounding level; forward error = residual times the
    // separation's inverse (up to ~1e3 on these draws), hence 1e-8.
    EXPECT_LT((Ac.transpose() * solved + solved * Ac + M).norm() / M.norm(), 1e-13)
        << "draw " << draw;
    EXPECT_LT(RelativeError(solved, Y), 1e-8) << "draw " << draw;
  }
}

TEST(RiccatiSensitivityTest, RejectsBadShapesAndUnstableClosedLoop) {
  const MatrixXd A = MatrixXd::Constant(1, 1, 1.0), B = MatrixXd::Constant(1, 1, 1.0);
  const MatrixXd R = MatrixXd::Identity(1, 1);
  // K = 0.5 leaves A - BK = 0.5: not Hurwitz.
  EXPECT_THROW(ContinuousRiccatiSensitivity(A, B, R, MatrixXd::Identity(1, 1),
                                            MatrixXd::Constant(1, 1, 0.5)),
               ContractError);
  EXPECT_THROW(ContinuousRiccatiSensitivity(A, B, R, MatrixXd::Identity(2, 2),
                                            MatrixXd::Constant(1, 1, 2.0)),
               ContractError);
  const ContinuousRiccatiSensitivity ok(A, B, R, MatrixXd::Identity(1, 1),
                                        MatrixXd::Constant(1, 1, 2.0));
  EXPECT_THROW(ok.Differentiate({.dA = MatrixXd::Identity(2, 2)}), ContractError);
}

}  // namespace
}  // namespace frlq
