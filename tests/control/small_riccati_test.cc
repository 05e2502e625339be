// TrySolveSmallContinuousRiccati, the fast path of the FRLQ synthesis. Oracles: the scalar CARE
// in closed form; agreement with the full solver (ContinuousRiccatiSolver, itself checked
// against CAREX and scipy in riccati_test / riccati_collections_test) on random FRLQ problems
// and random small LQ problems with cross terms; and that the fast path declines (returns
// nothing, so the full solver decides) every problem the full solver refuses or must diagnose.
#include "control/small_riccati.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "control/augmentation.h"
#include "control/frlq_synthesis.h"
#include "control/riccati.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;

// Both solvers return X to their relative residual 1e-10 at most, on equations of condition
// <= 1e8 (the fast path's limit); K of the random problems below agrees to a few 1e-14
// (measured worst 2e-13, GCC 12 -O3); 1e-10 is the bound asserted (the collections hold the
// full solver to 1e-8 against 60-digit references).
constexpr double kAgreement = 1e-10;

double Relative(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// The fast path's closed-loop poles (its own eigenvalue solver, RealEigenvalueSolver) against
// the full solver's (Eigen::EigenSolver of its own A - B K): every pole within kPoleAgreement
// relative (to max(1, |p|)) of one of the other's, both ways. The gains agree to kAgreement and
// the closed loops of these draws are well conditioned, so 1e-8 leaves room for eigenvalue
// sensitivity while catching a wrong or missing pole.
constexpr double kPoleAgreement = 1e-8;
double PoleMismatch(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::VectorXcd& x = pass == 0 ? a : b;
    const Eigen::VectorXcd& y = pass == 0 ? b : a;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < y.size(); ++j) nearest = std::min(nearest, std::abs(x[i] - y[j]));
      worst = std::max(worst, nearest / std::max(1.0, std::abs(x[i])));
    }
  }
  return worst;
}

TEST(SmallRiccatiTest, ScalarInClosedForm) {
  // a x' ... : 2 a X - b^2 X^2 / r + q = 0  =>  X = r (a + sqrt(a^2 + b^2 q / r)) / b^2.
  for (double a : {-3.0, 0.0, 2.0}) {
    const double b = 1.5, q = 4.0, r = 0.5;
    const RiccatiOptions options;
    const auto s = TrySolveSmallContinuousRiccati(MatrixXd::Constant(1, 1, a),
                                                  MatrixXd::Constant(1, 1, b),
                                                  MatrixXd::Constant(1, 1, q),
                                                  MatrixXd::Constant(1, 1, r), MatrixXd(), options);
    ASSERT_TRUE(s.has_value()) << a;
    const double X = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
    EXPECT_NEAR(s->X(0, 0), X, 1e-14 * X) << a;
    EXPECT_NEAR(s->K(0, 0), b * X / r, 1e-14 * b * X / r) << a;
    EXPECT_EQ(s->method, "sign-newton");
    EXPECT_LE(s->relative_residual, options.relative_residual_tolerance);
  }
}

// 30 random FRLQ problems (design model b/(s(s + a)), weight r (beta s + 1)/(alpha s + 1),
// q on a log scale): the fast path takes every one and agrees with the full solver.
TEST(SmallRiccatiTest, AgreesWithFullSolverOnRandomFrlqProblems) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int taken = 0;
  for (int draw = 0; draw < 30; ++draw) {
    const double a = 5.0 + 50.0 * unit(rng), b = 1.0 + 20.0 * unit(rng);
    const StateSpace model = MakeDampedDoubleIntegrator(a, b);
    const double alpha = std::pow(10.0, -3.0 + 2.0 * unit(rng));
    const double beta = alpha * (1.5 + 20.0 * unit(rng));
    const double q = std::pow(10.0, 6.0 * unit(rng));
    const AugmentedPlant aug = AugmentPlant(model, MakePaperWeights(alpha, beta, 1.0, q));
    const RiccatiOptions options;
    const auto fast =
        TrySolveSmallContinuousRiccati(aug.system.A, aug.system.B, aug.Q, aug.R, aug.N, options);
    ContinuousRiccatiSolver full(options);
    full.compute(aug.system.A, aug.system.B, aug.Q, aug.R, aug.N);
    ASSERT_EQ(full.info(), RiccatiStatus::kSuccess) << draw << ": " << full.message();
    if (!fast) continue;
    ++taken;
    const RiccatiSolution& f = full.solution();
    EXPECT_LE(Relative(fast->K, f.K), kAgreement) << "draw " << draw;
    EXPECT_LE(Relative(fast->X, f.X), kAgreement * std::max(1.0, f.condition_estimate) * 1e-2)
        << "draw " << draw;
    EXPECT_LE(PoleMismatch(fast->closed_loop_poles, f.closed_loop_poles), kPoleAgreement)
        << "draw " << draw;
    EXPECT_LE(fast->relative_residual, options.relative_residual_tolerance);
    EXPECT_LE(fast->gain_error_estimate, options.extended_refinement_gain_error);
    // The estimates have the full solver's definitions (same operator, other coordinates).
    EXPECT_NEAR(std::log10(fast->condition_estimate), std::log10(f.condition_estimate), 0.3)
        << draw;
    EXPECT_NEAR(std::log10(fast->inverse_separation), std::log10(f.inverse_separation), 1e-6)
        << draw;
  }
  EXPECT_EQ(taken, 30);
}

// 40 random LQ problems, n 1..6, m 1..3, with cross terms (Q_r >= 0 by construction), A with
// unstable modes: whenever the fast path answers, the full solver succeeds and agrees.
TEST(SmallRiccatiTest, AgreesWithFullSolverOnRandomLqProblems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  int taken = 0;
  for (int draw = 0; draw < 40; ++draw) {
    const int n = 1 + draw % 6, m = 1 + draw % 3;
    const MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    const MatrixXd B = MatrixXd::NullaryExpr(n, m, [&] { return normal(rng); });
    const MatrixXd Cq = MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    const MatrixXd Rf = MatrixXd::NullaryExpr(m, m, [&] { return normal(rng); });
    const MatrixXd R = Rf * Rf.transpose() + MatrixXd::Identity(m, m);
    const MatrixXd N = 0.3 * MatrixXd::NullaryExpr(n, m, [&] { return normal(rng); });
    // Q = Cq'Cq + N R^-1 N' keeps Q - N R^-1 N' = Cq'Cq >= 0.
    const MatrixXd Q = Cq.transpose() * Cq + N * R.llt().solve(N.transpose());
    const RiccatiOptions options;
    const auto fast = TrySolveSmallContinuousRiccati(A, B, Q, R, N, options);
    ContinuousRiccatiSolver full(options);
    full.compute(A, B, Q, R, N);
    if (!fast) continue;
    ++taken;
    ASSERT_EQ(full.info(), RiccatiStatus::kSuccess) << draw << ": " << full.message();
    EXPECT_LE(Relative(fast->K, full.solution().K), kAgreement) << "draw " << draw;
    EXPECT_LE(Relative(fast->X, full.solution().X), kAgreement) << "draw " << draw;
    EXPECT_LE(PoleMismatch(fast->closed_loop_poles, full.solution().closed_loop_poles),
              kPoleAgreement)
        << "draw " << draw;
    for (Eigen::Index i = 0; i < fast->closed_loop_poles.size(); ++i) {
      EXPECT_LT(fast->closed_loop_poles[i].real(), 0.0);
    }
  }
  EXPECT_GE(taken, 36);  // well-conditioned draws: nearly all taken
}

// Problems the full solver refuses or must diagnose: the fast path leaves them to it.
TEST(SmallRiccatiTest, DeclinesWhatTheFullSolverMustDecide) {
  const RiccatiOptions options;
  // Unstabilizable: unstable mode with B = 0 on it.
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  A << 1.0, 0.0, 0.0, -1.0;
  B << 0.0, 1.0;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q, R, MatrixXd(), options));
  // Undetectable: unstable mode not seen by Q.
  B << 1.0, 1.0;
  MatrixXd Q_blind = MatrixXd::Zero(2, 2);
  Q_blind(1, 1) = 1.0;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q_blind, R, MatrixXd(), options));
  // Hamiltonian eigenvalues on the axis: undamped oscillator, unseen and uncontrolled.
  MatrixXd Osc(2, 2);
  Osc << 0.0, 1.0, -1.0, 0.0;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(Osc, MatrixXd::Zero(2, 1), MatrixXd::Zero(2, 2), R,
                                              MatrixXd(), options));
  // Indefinite Q, asymmetric Q, R not positive definite, non-finite data.
  MatrixXd Q_indefinite = -MatrixXd::Identity(2, 2);
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q_indefinite, R, MatrixXd(), options));
  MatrixXd Q_asym = Q;
  Q_asym(0, 1) = 0.5;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q_asym, R, MatrixXd(), options));
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q, -R, MatrixXd(), options));
  MatrixXd A_nan = A;
  A_nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A_nan, B, Q, R, MatrixXd(), options));
  // Too large for the fast path, and options it does not implement.
  const int big = kSmallRiccatiMaxStates + 1;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(-MatrixXd::Identity(big, big), MatrixXd::Ones(big, 1),
                                              MatrixXd::Identity(big, big), R, MatrixXd(),
                                              options));
  RiccatiOptions indefinite = options;
  indefinite.allow_indefinite_q = true;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q, R, MatrixXd(), indefinite));
  RiccatiOptions no_refinement = options;
  no_refinement.max_refinement_steps = 0;
  EXPECT_FALSE(TrySolveSmallContinuousRiccati(A, B, Q, R, MatrixXd(), no_refinement));
  // A solvable one is taken (control for the declines above).
  EXPECT_TRUE(TrySolveSmallContinuousRiccati(A, B, Q, R, MatrixXd(), options));
}

// The synthesis with the fast path gives the gains of the full solver (the paper's weights on
// the paper's model, 5.588 / 31.623 / 1.209 in the paper's coordinates, frlq_synthesis_test).
TEST(SmallRiccatiTest, SynthesisUsesTheFastPathOnThePaperProblem) {
  const FrlqSynthesis s = SynthesizeFrlq(MakePaperDesignModel(), MakePaperWeights());
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(s.riccati.method, "sign-newton");
  const AugmentedPlant& aug = s.augmented;
  ContinuousRiccatiSolver full;
  full.compute(aug.system.A, aug.system.B, aug.Q, aug.R, aug.N);
  ASSERT_EQ(full.info(), RiccatiStatus::kSuccess);
  EXPECT_LE(Relative(s.K, full.solution().K), kAgreement);
}

}  // namespace
}  // namespace frlq
