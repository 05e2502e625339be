// Tests of the continuous algebraic Riccati solver (src/control/riccati.h).
//
// Oracles: closed-form solutions (scalar, double integrator, cross term by completing the square,
// CAREX examples with known X), reference solutions from scipy with provenance in
// tests/data/riccati/README.md, and property checks (residual, Hurwitz closed loop, X = X' >= 0).
#include "control/riccati.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "core/input_error.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Closed-form and well-conditioned problems: X is a smooth function of the data with condition
// of order 1..1e3, so 1e-12 relative (a few thousand ulps) is the achievable agreement.
constexpr double kAnalyticTolerance = 1e-12;
// Against scipy (itself accurate to its printed relative residual, <= 4e-14 on these families):
// 1e-10 relative leaves room for the condition number (< 1e3) times both solvers' rounding.
constexpr double kReferenceTolerance = 1e-10;
// Symmetry of the returned X: the solver symmetrizes, so it is exact up to rounding.
constexpr double kSymmetryTolerance = 1e-14;
// PSD check: min eigenvalue may be -eps·||X|| after rounding when X is singular.
constexpr double kPsdTolerance = 1e-12;

double RelativeError(const MatrixXd& actual, const MatrixXd& expected) {
  return (actual - expected).norm() / std::max(expected.norm(), 1e-300);
}

MatrixXd Mat(const nlohmann::json& rows) {
  const Eigen::Index r = static_cast<Eigen::Index>(rows.size());
  const Eigen::Index c = r == 0 ? 0 : static_cast<Eigen::Index>(rows[0].size());
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) M(i, j) = rows[i][j].get<double>();
  return M;
}

nlohmann::json LoadFamily(const std::string& name) {
  const std::string path = std::string(FRLQ_SOURCE_DIR) + "/tests/data/riccati/" + name + ".json";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  return nlohmann::json::parse(in);
}

// Asserts the properties every returned solution must have.
void ExpectValidSolution(const RiccatiSolution& s, const MatrixXd& A, const MatrixXd& B,
                         const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N,
                         double residual_tolerance = RiccatiOptions{}.relative_residual_tolerance) {
  const Eigen::Index n = A.rows();
  ASSERT_EQ(s.X.rows(), n);
  ASSERT_EQ(s.X.cols(), n);
  ASSERT_EQ(s.K.rows(), B.cols());
  ASSERT_EQ(s.K.cols(), n);
  EXPECT_LE((s.X - s.X.transpose()).norm(), kSymmetryTolerance * std::max(1.0, s.X.norm()));
  Eigen::SelfAdjointEigenSolver<MatrixXd> x_eigen(s.X);
  EXPECT_GE(x_eigen.eigenvalues().minCoeff(), -kPsdTolerance * std::max(1.0, s.X.norm()));
  // K = R^-1 (B'X + N') and the residual recomputed here, independently of the solver.
  const MatrixXd Nz = N.size() == 0 ? MatrixXd::Zero(n, B.cols()) : N;
  const MatrixXd K = R.llt().solve(B.transpose() * s.X + Nz.transpose());
  EXPECT_LE((K - s.K).norm(), 1e-10 * std::max(1.0, K.norm()));
  const MatrixXd res = A.transpose() * s.X + s.X * A - (s.X * B + Nz) * K + Q;
  const double denominator = Q.norm() + 2 * (s.X * A).norm() + ((s.X * B + Nz) * K).norm();
  EXPECT_LE(res.norm() / denominator, residual_tolerance);
  EXPECT_LE(s.relative_residual, residual_tolerance);
  Eigen::EigenSolver<MatrixXd> cl(A - B * s.K);
  EXPECT_LT(cl.eigenvalues().real().maxCoeff(), 0.0);
  ASSERT_EQ(s.closed_loop_poles.size(), n);
  EXPECT_LT(s.closed_loop_poles.real().maxCoeff(), 0.0);
}

RiccatiSolution SolveOrFail(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                            const MatrixXd& R, const MatrixXd& N = MatrixXd(),
                            const RiccatiOptions& options = {}) {
  ContinuousRiccatiSolver solver(options);
  solver.compute(A, B, Q, R, N);
  EXPECT_EQ(solver.info(), RiccatiStatus::kSuccess) << solver.message();
  if (solver.info() != RiccatiStatus::kSuccess) return {};
  return solver.solution();
}

void ExpectRefusal(RiccatiStatus expected_status, const std::string& expected_text,
                   const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                   const MatrixXd& N = MatrixXd()) {
  ContinuousRiccatiSolver solver;
  solver.compute(A, B, Q, R, N);
  EXPECT_EQ(solver.info(), expected_status) << ToString(solver.info()) << ": " << solver.message();
  EXPECT_NE(solver.message().find(expected_text), std::string::npos) << solver.message();
  EXPECT_THROW(solver.solution(), ContractError);
  EXPECT_THROW(SolveContinuousRiccati(A, B, Q, R, N), std::runtime_error);
}

// ---------------------------------------------------------------- analytic cases

TEST(RiccatiAnalytic, ScalarMatchesClosedForm) {
  struct Case {
    double a, b, q, r;
  };
  for (const Case& c : {Case{1, 2, 3, 0.5}, Case{-2, 1, 1, 1}, Case{0, 1, 4, 2},
                        Case{5, 0.1, 100, 1e-2}, Case{-1e3, 1, 1e-3, 1}}) {
    const MatrixXd A = MatrixXd::Constant(1, 1, c.a), B = MatrixXd::Constant(1, 1, c.b),
                   Q = MatrixXd::Constant(1, 1, c.q), R = MatrixXd::Constant(1, 1, c.r);
    const RiccatiSolution s = SolveOrFail(A, B, Q, R);
    ASSERT_EQ(s.X.size(), 1);
    // x = (a + s) r / b^2 with s = sqrt(a^2 + b^2 q / r); for a < 0 the equal form q / (s - a)
    // avoids the cancellation in a + s.
    const double s_root = std::sqrt(c.a * c.a + c.b * c.b * c.q / c.r);
    const double x = c.a >= 0 ? (c.a + s_root) * c.r / (c.b * c.b) : c.q / (s_root - c.a);
    EXPECT_NEAR(s.X(0, 0), x, kAnalyticTolerance * std::abs(x)) << c.a << " " << c.b;
    EXPECT_NEAR(s.closed_loop_poles(0).real(), -std::sqrt(c.a * c.a + c.b * c.b * c.q / c.r),
                kAnalyticTolerance * std::max(1.0, std::abs(c.a)));
    ExpectValidSolution(s, A, B, Q, R, MatrixXd());
  }
}

// Double integrator x1' = x2, x2' = u with cost q x1^2 + r u^2: K = [sqrt(q/r), sqrt(2 sqrt(q/r))],
// X12 = sqrt(q r), X22 = r K2, X11 = X12 X22 / r.
MatrixXd DoubleIntegratorX(double q, double r) {
  const double k1 = std::sqrt(q / r), k2 = std::sqrt(2 * std::sqrt(q / r));
  MatrixXd X(2, 2);
  X << std::sqrt(q * r) * r * k2 / r, std::sqrt(q * r), std::sqrt(q * r), r * k2;
  (void)k1;
  return X;
}

TEST(RiccatiAnalytic, DoubleIntegratorMatchesClosedForm) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (double q : {1.0, 1000.0, 1e-4}) {
    for (double r : {1.0, 0.01, 50.0}) {
      MatrixXd Q = MatrixXd::Zero(2, 2);
      Q(0, 0) = q;
      const MatrixXd R = MatrixXd::Constant(1, 1, r);
      const RiccatiSolution s = SolveOrFail(A, B, Q, R);
      ASSERT_EQ(s.K.size(), 2);
      EXPECT_NEAR(s.K(0, 0), std::sqrt(q / r), kAnalyticTolerance * std::sqrt(q / r));
      const double k2 = std::sqrt(2 * std::sqrt(q / r));
      EXPECT_NEAR(s.K(0, 1), k2, kAnalyticTolerance * k2);
      EXPECT_LE(RelativeError(s.X, DoubleIntegratorX(q, r)), kAnalyticTolerance);
      ExpectValidSolution(s, A, B, Q, R, MatrixXd());
    }
  }
}

// Completing the square: with A = A0 + B R^-1 N', Q = Q0 + N R^-1 N' the cross-term problem has
// the same X as (A0, B, Q0, R) and K = K0 + R^-1 N'. A0, Q0 = double integrator, so X is known.
TEST(RiccatiAnalytic, CrossTermEqualsCompletedSquare) {
  const double q = 10.0, r = 2.0;
  MatrixXd A0(2, 2), B(2, 1), N(2, 1);
  A0 << 0, 1, 0, 0;
  B << 0, 1;
  N << 3.0, -1.5;
  const MatrixXd R = MatrixXd::Constant(1, 1, r);
  MatrixXd Q0 = MatrixXd::Zero(2, 2);
  Q0(0, 0) = q;
  const MatrixXd A = A0 + B * N.transpose() / r;
  const MatrixXd Q = Q0 + N * N.transpose() / r;
  const RiccatiSolution s = SolveOrFail(A, B, Q, R, N);
  EXPECT_LE(RelativeError(s.X, DoubleIntegratorX(q, r)), kAnalyticTolerance);
  MatrixXd K0(1, 2);
  K0 << std::sqrt(q / r), std::sqrt(2 * std::sqrt(q / r));
  EXPECT_LE(RelativeError(s.K, K0 + N.transpose() / r), kAnalyticTolerance);
  ExpectValidSolution(s, A, B, Q, R, N);
}

// CAREX example (Benner, Laub, Mehrmann; "Example 9" in the Modelica_LinearSystems2 numbering):
// A = [0 eps; 0 0], B = [0; 1], Q = I, R = 1; X = [h/eps, 1; 1, h], h = sqrt(1 + 2 eps).
// ||X|| grows like 1/eps: the solution is ill-conditioned as eps -> 0.
TEST(RiccatiCarex, ScalingParameterExampleMatchesClosedForm) {
  for (double eps : {1.0, 1e-2, 1e-4, 1e-6}) {
    MatrixXd A(2, 2), B(2, 1);
    A << 0, eps, 0, 0;
    B << 0, 1;
    const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
    const double h = std::sqrt(1 + 2 * eps);
    MatrixXd X(2, 2);
    X << h / eps, 1, 1, h;
    const RiccatiSolution s = SolveOrFail(A, B, Q, R);
    // Condition grows like 1/eps; 1e-12 relative still holds to eps = 1e-6 (measured ~1e-15).
    EXPECT_LE(RelativeError(s.X, X), kAnalyticTolerance) << "eps = " << eps;
    ExpectValidSolution(s, A, B, Q, R, MatrixXd());
  }
}

// CAREX example ("Example 7" there): A = diag(1, -2), B = [eps; 0], Q = C'C with C = [1 1], R = 1.
// (A, B) tends to unstabilizable as eps -> 0; X11 = (1 + h)/eps^2 grows, h = sqrt(1 + eps^2).
TEST(RiccatiCarex, NearlyUnstabilizableExampleMatchesClosedForm) {
  for (double eps : {1.0, 1e-2, 1e-4}) {
    MatrixXd A(2, 2), B(2, 1), C(1, 2);
    A << 1, 0, 0, -2;
    B << eps, 0;
    C << 1, 1;
    const MatrixXd Q = C.transpose() * C, R = MatrixXd::Identity(1, 1);
    const double h = std::sqrt(1 + eps * eps);
    MatrixXd X(2, 2);
    X << (1 + h) / (eps * eps), 1 / (2 + h), 1 / (2 + h),
        0.25 * (1 - eps * eps / ((2 + h) * (2 + h)));
    const RiccatiSolution s = SolveOrFail(A, B, Q, R);
    // X11 ~ 2/eps^2 dominates the norm; the small entries are checked separately to 1e-8
    // absolute (their absolute error is bounded by eps_machine·||X|| ~ 1e-8 at eps = 1e-4).
    EXPECT_LE(RelativeError(s.X, X), kAnalyticTolerance) << "eps = " << eps;
    EXPECT_NEAR(s.X(1, 1), X(1, 1), 1e-8) << "eps = " << eps;
    ExpectValidSolution(s, A, B, Q, R, MatrixXd());
  }
}

// ---------------------------------------------------------------- scipy references

void CheckFamily(const std::string& family, double tolerance) {
  const nlohmann::json data = LoadFamily(family);
  ASSERT_TRUE(data.contains("provenance"));
  ASSERT_FALSE(data["cases"].empty());
  for (const auto& c : data["cases"]) {
    SCOPED_TRACE(c["name"].get<std::string>());
    const MatrixXd A = Mat(c["A"]), B = Mat(c["B"]), Q = Mat(c["Q"]), R = Mat(c["R"]),
                   N = Mat(c["N"]), X = Mat(c["X"]);
    const RiccatiSolution s = SolveOrFail(A, B, Q, R, N);
    if (s.X.size() == 0) continue;
    EXPECT_LE(RelativeError(s.X, X), tolerance);
    ExpectValidSolution(s, A, B, Q, R, N);
  }
}

TEST(RiccatiReference, RandomWellConditionedMatchesScipy) {
  CheckFamily("random", kReferenceTolerance);
}

TEST(RiccatiReference, FrlqPaperAugmentedSystemMatchesScipy) {
  CheckFamily("frlq_paper", kReferenceTolerance);
}

// X = T X0 T for a diagonal T spanning 16 decades; relative (Frobenius) agreement is dominated by
// the largest entries, so the same tolerance applies.
TEST(RiccatiReference, BadlyScaledMatchesExactScaling) {
  CheckFamily("badly_scaled", kReferenceTolerance);
}

// CAREX ill-conditioned examples, agreement with scipy limited by conditioning:
//  - near-axis example: Hamiltonian eigenvalues at about +-eps^2/2 +- i, so X's sensitivity grows
//    like 2/eps^2; at eps = 1e-4 that is 2e8 x eps_machine ~ 4e-8 for either solver (measured
//    3e-8 apart). eps = 1e-6 puts them at 5e-13, inside the default axis tolerance (see
//    RiccatiCarex.NearAxisExampleRefusedByDefaultSolvedWithSmallerTolerance).
//  - stiff example (entries to 1e6): scipy's X has relative residual up to 1.5e-11.
// Asked: 1e-6 relative, i.e. the conditioning bound with a factor of ~25 margin.
TEST(RiccatiReference, CarexIllConditionedMatchesScipy) { CheckFamily("carex", 1e-6); }

// CAREX 2.8 at eps = 1e-6: Hamiltonian eigenvalues 5e-13 from the axis. A stabilizing solution
// exists (the PBH tests pass), so a refusal may only be a numerical one (kIllConditioned), never
// "no stabilizing solution". Changed for issue 12 ("never refuse a solvable problem"): this test
// used to expect the default options to refuse; now the default retries near the axis
// (RiccatiOptions::resolve_near_axis) and returns K accurate to the 60-digit reference (mpmath,
// tests/data/riccati/carex_mp.json, case carex2.8_eps1e-06; measured 2.9e-10, its own estimate
// 3.1e-10), while X (condition 2e13) is only accurate to ~4e-4 -- which forward_error_estimate
// says. The old behaviour stays available with resolve_near_axis = false.
TEST(RiccatiCarex, NearAxisExampleRefusedByDefaultSolvedWithSmallerTolerance) {
  const double eps = 1e-6;
  MatrixXd A(4, 4);
  A << -eps, 1, 0, 0, -1, -eps, 0, 0, 0, 0, eps, 1, 0, 0, -1, eps;
  const MatrixXd B = MatrixXd::Ones(4, 1), Q = MatrixXd::Ones(4, 4), R = MatrixXd::Ones(1, 1);
  MatrixXd K_reference(1, 4);
  K_reference << 0.9999990000015, 0.9999989999995, 1.0000010000015, 1.0000009999995;
  constexpr double kGainTolerance = 1e-8;  // the issue's requirement

  RiccatiOptions strict;
  strict.resolve_near_axis = false;
  ContinuousRiccatiSolver refusing(strict);
  refusing.compute(A, B, Q, R);
  EXPECT_EQ(refusing.info(), RiccatiStatus::kIllConditioned) << refusing.message();
  EXPECT_NE(refusing.message().find("imaginary axis"), std::string::npos) << refusing.message();
  EXPECT_THROW(refusing.solution(), ContractError);

  const RiccatiSolution by_default = SolveOrFail(A, B, Q, R);
  ExpectValidSolution(by_default, A, B, Q, R, MatrixXd());
  EXPECT_LE(RelativeError(by_default.K, K_reference), kGainTolerance);
  EXPECT_LE(by_default.gain_error_estimate, 1e-8);
  // X is ill-conditioned and says so: its error estimate stays far above rounding (1.8e-7 after
  // the extended-precision refinement, which now runs on every result whose gain error estimate
  // exceeds RiccatiOptions::extended_refinement_gain_error; ~1e-5 from the double stage alone),
  // while the gain is accurate.
  EXPECT_GE(by_default.forward_error_estimate, 1e-8);
  EXPECT_NE(by_default.method.find("near-axis"), std::string::npos) << by_default.method;

  RiccatiOptions options;
  options.imaginary_axis_tolerance = 1e-14;
  const RiccatiSolution s = SolveOrFail(A, B, Q, R, MatrixXd(), options);
  ExpectValidSolution(s, A, B, Q, R, MatrixXd());
  EXPECT_LE(RelativeError(s.K, K_reference), kGainTolerance);
}

// ---------------------------------------------------------------- refusals

TEST(RiccatiRefusal, UnstabilizableMode) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, 2;
  B << 1, 0;
  ExpectRefusal(RiccatiStatus::kNoStabilizingSolution, "stabiliz", A, B, MatrixXd::Identity(2, 2),
                MatrixXd::Identity(1, 1));
}

TEST(RiccatiRefusal, UndetectableUnstableMode) {
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Zero(2, 2);
  A << 1, 0, 0, -1;
  B << 1, 1;
  Q(1, 1) = 1;  // Q = 0 on the unstable mode
  ExpectRefusal(RiccatiStatus::kNoStabilizingSolution, "not detectable", A, B, Q,
                MatrixXd::Identity(1, 1));
}

// The converse of the refusal: Q = 0 on a STABLE mode is fine (detectable); X is singular there.
TEST(RiccatiAnalytic, UnobservableStableModeGivesSingularX) {
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Zero(2, 2);
  A << 1, 0, 0, -1;
  B << 1, 1;
  Q(0, 0) = 3;  // the stable mode x2 is not weighted
  const MatrixXd R = MatrixXd::Identity(1, 1);
  const RiccatiSolution s = SolveOrFail(A, B, Q, R);
  ExpectValidSolution(s, A, B, Q, R, MatrixXd());
  // Scalar CARE on x1 (a = 1, b = 1, q = 3, r = 1): x = 1 + 2 = 3; the x2 row/column vanish
  // because leaving x2 alone is free and stable.
  EXPECT_NEAR(s.X(0, 0), 3.0, kAnalyticTolerance * 3);
  EXPECT_NEAR(s.X(1, 1), 0.0, kAnalyticTolerance * 3);
  EXPECT_NEAR(s.X(0, 1), 0.0, kAnalyticTolerance * 3);
}

TEST(RiccatiRefusal, UncontrollableImaginaryAxisMode) {
  MatrixXd A = MatrixXd::Zero(3, 3), B = MatrixXd::Zero(3, 1);
  A(0, 1) = 1;
  A(1, 0) = -1;
  A(2, 2) = -1;
  B(2, 0) = 1;
  ExpectRefusal(RiccatiStatus::kNoStabilizingSolution, "imaginary axis", A, B,
                MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1));
}

TEST(RiccatiRefusal, RNotPositiveDefinite) {
  MatrixXd A(1, 1), B(1, 1);
  A << -1;
  B << 1;
  ExpectRefusal(RiccatiStatus::kInvalidInput, "R is not positive definite", A, B,
                MatrixXd::Identity(1, 1), MatrixXd::Constant(1, 1, -1.0));
  MatrixXd B2(1, 2), R2(2, 2);
  B2 << 1, 1;
  R2 << 1, 2, 2, 1;
  ExpectRefusal(RiccatiStatus::kInvalidInput, "R is not positive definite", A, B2,
                MatrixXd::Identity(1, 1), R2);
  ExpectRefusal(RiccatiStatus::kInvalidInput, "R is not positive definite", A, B,
                MatrixXd::Identity(1, 1), MatrixXd::Zero(1, 1));
}

TEST(RiccatiRefusal, QNotPositiveSemidefinite) {
  MatrixXd A = -MatrixXd::Identity(2, 2), B = MatrixXd::Identity(2, 1);
  MatrixXd Q(2, 2);
  Q << 1, 0, 0, -0.5;
  ExpectRefusal(RiccatiStatus::kInvalidInput, "minimum eigenvalue -0.5", A, B, Q,
                MatrixXd::Identity(1, 1));
  // Q >= 0 but Q - N R^-1 N' indefinite.
  MatrixXd N(2, 1);
  N << 2, 0;
  ExpectRefusal(RiccatiStatus::kInvalidInput, "Q - N R^-1 N'", A, B, MatrixXd::Identity(2, 2),
                MatrixXd::Identity(1, 1), N);
}

TEST(RiccatiRefusal, NonFiniteInput) {
  MatrixXd A = -MatrixXd::Identity(2, 2), B = MatrixXd::Identity(2, 1);
  MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  MatrixXd bad = A;
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  ExpectRefusal(RiccatiStatus::kInvalidInput, "A has a non-finite", bad, B, Q, R);
  MatrixXd bad_q = Q;
  bad_q(1, 1) = std::numeric_limits<double>::infinity();
  ExpectRefusal(RiccatiStatus::kInvalidInput, "Q has a non-finite", A, B, bad_q, R);
  MatrixXd bad_n = MatrixXd::Zero(2, 1);
  bad_n(0, 0) = -std::numeric_limits<double>::infinity();
  ExpectRefusal(RiccatiStatus::kInvalidInput, "N has a non-finite", A, B, Q, R, bad_n);
}

TEST(RiccatiRefusal, WrongShapes) {
  const MatrixXd A = -MatrixXd::Identity(2, 2), B = MatrixXd::Identity(2, 1);
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  ExpectRefusal(RiccatiStatus::kInvalidInput, "A is 2x3", MatrixXd::Zero(2, 3), B, Q, R);
  ExpectRefusal(RiccatiStatus::kInvalidInput, "A is 0x0", MatrixXd(), MatrixXd(), MatrixXd(),
                MatrixXd());
  ExpectRefusal(RiccatiStatus::kInvalidInput, "B is 3x1", A, MatrixXd::Ones(3, 1), Q, R);
  ExpectRefusal(RiccatiStatus::kInvalidInput, "B is 2x0", A, MatrixXd::Zero(2, 0), Q, R);
  ExpectRefusal(RiccatiStatus::kInvalidInput, "Q is 3x3", A, B, MatrixXd::Identity(3, 3), R);
  ExpectRefusal(RiccatiStatus::kInvalidInput, "R is 2x2", A, B, Q, MatrixXd::Identity(2, 2));
  ExpectRefusal(RiccatiStatus::kInvalidInput, "N is 1x2", A, B, Q, R, MatrixXd::Zero(1, 2));
  MatrixXd asymmetric = Q;
  asymmetric(0, 1) = 0.5;
  ExpectRefusal(RiccatiStatus::kInvalidInput, "Q is not symmetric", A, B, asymmetric, R);
}

TEST(RiccatiRefusal, SolutionBeforeComputeThrows) {
  ContinuousRiccatiSolver solver;
  EXPECT_NE(solver.info(), RiccatiStatus::kSuccess);
  EXPECT_THROW(solver.solution(), ContractError);
}

TEST(RiccatiOptions, IsValidNamesTheField) {
  std::string error;
  EXPECT_TRUE(RiccatiOptions{}.IsValid(&error)) << error;
  RiccatiOptions options;
  options.imaginary_axis_tolerance = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("imaginary_axis_tolerance"), std::string::npos);
  options = {};
  options.max_refinement_steps = -1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_refinement_steps"), std::string::npos);
  options = {};
  options.relative_residual_tolerance = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("relative_residual_tolerance"), std::string::npos);
  options = {};
  options.max_subspace_condition = 0.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_subspace_condition"), std::string::npos);
  EXPECT_THROW(ContinuousRiccatiSolver{options}, ContractError);
}

// ---------------------------------------------------------------- refinement

// CAREX stiff example with eps = 1e-6 (entries of order 1e6): the Schur solution alone misses the
// 1e-10 relative residual (measured 1.7e-9 with scaling, 5e-4 without), so the solver must report
// kNotConverged when refinement is disabled, and reach the tolerance with Newton-Kleinman steps
// (measured: 1 step to 8e-17 with scaling, 2 steps to 6e-14 without).
TEST(RiccatiRefinement, NewtonKleinmanReachesToleranceOnStiffExample) {
  const double eps = 1e-6;
  MatrixXd A(4, 4), B(4, 1);
  A << 0, 0.4, 0, 0, 0, 0, 0.345, 0, 0, -0.524 / eps, -0.465 / eps, 0.262 / eps, 0, 0, 0, -1 / eps;
  B << 0, 0, 0, 1 / eps;
  MatrixXd Q = MatrixXd::Zero(4, 4);
  Q(0, 0) = 1;
  Q(2, 2) = 1;
  const MatrixXd R = MatrixXd::Identity(1, 1);

  RiccatiOptions no_refinement;
  no_refinement.max_refinement_steps = 0;
  ContinuousRiccatiSolver schur_only(no_refinement);
  schur_only.compute(A, B, Q, R);
  EXPECT_EQ(schur_only.info(), RiccatiStatus::kNotConverged) << schur_only.message();
  EXPECT_NE(schur_only.message().find("relative residual"), std::string::npos);
  EXPECT_THROW(schur_only.solution(), ContractError);

  const RiccatiSolution refined = SolveOrFail(A, B, Q, R);
  EXPECT_GE(refined.refinement_steps, 1);
  ExpectValidSolution(refined, A, B, Q, R, MatrixXd());

  RiccatiOptions unscaled;
  unscaled.scale_hamiltonian = false;
  const RiccatiSolution refined_unscaled = SolveOrFail(A, B, Q, R, MatrixXd(), unscaled);
  EXPECT_GE(refined_unscaled.refinement_steps, 1);
  ExpectValidSolution(refined_unscaled, A, B, Q, R, MatrixXd());
  EXPECT_LE(RelativeError(refined_unscaled.X, refined.X), 1e-10);
}

// ---------------------------------------------------------------- properties

TEST(RiccatiProperty, RandomStabilizableProblems) {
  std::mt19937 generator(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](Eigen::Index r, Eigen::Index c) {
    MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < c; ++j) M(i, j) = normal(generator);
    return M;
  };
  int solved = 0;
  for (int n = 1; n <= 10; ++n) {
    for (int trial = 0; trial < 5; ++trial) {
      const int m = 1 + trial % 3;
      const MatrixXd A = random(n, n) / std::sqrt(double(n));
      const MatrixXd B = random(n, m);  // generic B: (A, B) controllable with probability 1
      const MatrixXd C = random(std::max(1, n / 2), n);
      const MatrixXd Qr = C.transpose() * C;  // PSD, generically observable
      const MatrixXd F = random(m, m);
      const MatrixXd R = F * F.transpose() + MatrixXd::Identity(m, m);
      const MatrixXd N = 0.3 * random(n, m);
      MatrixXd Q = Qr + N * R.llt().solve(N.transpose());
      Q = 0.5 * (Q + Q.transpose()).eval();
      SCOPED_TRACE("n = " + std::to_string(n) + ", trial " + std::to_string(trial));
      const RiccatiSolution s = SolveOrFail(A, B, Q, R, N);
      if (s.X.size() == 0) continue;
      ExpectValidSolution(s, A, B, Q, R, N);
      ++solved;
    }
  }
  EXPECT_EQ(solved, 50);
}

// Solving twice with the same solver object (the tuning loop does this) gives identical results.
TEST(RiccatiProperty, SolverIsReusable) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  MatrixXd Q = MatrixXd::Zero(2, 2);
  Q(0, 0) = 1;
  ContinuousRiccatiSolver solver;
  solver.compute(A, B, Q, MatrixXd::Identity(1, 1));
  ASSERT_EQ(solver.info(), RiccatiStatus::kSuccess);
  const MatrixXd first = solver.solution().X;
  MatrixXd bad = A;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  solver.compute(bad, B, Q, MatrixXd::Identity(1, 1));
  EXPECT_EQ(solver.info(), RiccatiStatus::kInvalidInput);
  solver.compute(A, B, Q, MatrixXd::Identity(1, 1));
  ASSERT_EQ(solver.info(), RiccatiStatus::kSuccess);
  EXPECT_EQ(solver.solution().X, first);
}

}  // namespace
}  // namespace frlq
