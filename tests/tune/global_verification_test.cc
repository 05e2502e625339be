// Tests of the global verification (sample-and-compare, landscape) on analytic problems whose
// global optimum is known: a projection onto a half-plane (20 random draws: the verdict is
// optimizer_best and no feasible sample beats the analytic optimum), a double well where a local
// optimizer started in the wrong basin stops at the local minimum (sample_better), the
// feasibility tolerance at its edge, reproducibility, refusals.
#include "tune/global_verification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/input_error.h"
#include "tune/optimizer.h"

namespace frlq {
namespace {

// minimize 1 + |x - c|^2 on [0, 1]^n subject to x_0 + x_1 <= s. Analytic optimum: x = c when
// c_0 + c_1 <= s, else c - ((c_0 + c_1 - s) / 2) (e_0 + e_1) (the projection onto the line),
// f* = 1 + (c_0 + c_1 - s)^2 / 2. The 1 keeps f* away from 0 (relative gaps).
class ProjectionProblem final : public OptimizationProblem {
 public:
  ProjectionProblem(Eigen::VectorXd c, double s) : c_(std::move(c)), s_(s) {}
  int num_variables() const override { return static_cast<int>(c_.size()); }
  int num_constraints() const override { return 1; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::VectorXd::Zero(c_.size()); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::VectorXd::Ones(c_.size()); }
  Eigen::VectorXd initial_point() const override {
    return Eigen::VectorXd::Constant(c_.size(), 0.1);
  }
  double Objective(const Eigen::VectorXd& x) override { return 1.0 + (x - c_).squaredNorm(); }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override {
    return Eigen::VectorXd::Constant(1, x[0] + x[1] - s_);
  }
  Eigen::VectorXd Optimum() const {
    Eigen::VectorXd x = c_;
    const double excess = c_[0] + c_[1] - s_;
    if (excess > 0.0) {
      x[0] -= excess / 2.0;
      x[1] -= excess / 2.0;
    }
    return x;
  }
  double OptimalObjective() const {
    const double excess = std::max(0.0, c_[0] + c_[1] - s_);
    return 1.0 + excess * excess / 2.0;
  }

 private:
  Eigen::VectorXd c_;
  double s_;
};

// Two Gaussian wells on [0, 1]^2: f = 2 - exp(-|x - a|^2 / w) - 2 exp(-|x - b|^2 / w), w = 0.02,
// a = (0.2, 0.2), b = (0.8, 0.8). The wells are 0.85 apart (30 widths), so the local minima are
// at a and b to within 1e-9: f(a) ~ 1, f(b) ~ 0 (the global one). A point with f < f(a) lies
// within r < 0.118 of b (2 exp(-r^2/w) > 1): 4.4 % of the square.
class DoubleWellProblem final : public OptimizationProblem {
 public:
  int num_variables() const override { return 2; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector2d::Zero(); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector2d::Ones(); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(0.12, 0.15); }
  double Objective(const Eigen::VectorXd& x) override {
    const double w = 0.02;
    return 2.0 - std::exp(-(x - Eigen::Vector2d(0.2, 0.2)).squaredNorm() / w) -
           2.0 * std::exp(-(x - Eigen::Vector2d(0.8, 0.8)).squaredNorm() / w);
  }
};

// f = x_0 on [0, 1]^2 with one constant constraint g = level (feasible iff level <= tolerance),
// or, with threshold >= 0, g = threshold - x_0 (feasible for x_0 >= threshold).
class ConstantConstraintProblem final : public OptimizationProblem {
 public:
  ConstantConstraintProblem(double level, double threshold = -1.0)
      : level_(level), threshold_(threshold) {}
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector2d::Zero(); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector2d::Ones(); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(0.5, 0.5); }
  double Objective(const Eigen::VectorXd& x) override { return 1.0 + x[0]; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override {
    return Eigen::VectorXd::Constant(1, threshold_ >= 0.0 ? threshold_ - x[0] : level_);
  }

 private:
  double level_, threshold_;
};

TEST(GlobalVerificationTest, NoFeasibleSampleBeatsTheAnalyticOptimum) {
  std::mt19937_64 rng(424242);
  std::uniform_real_distribution<double> centre(0.4, 0.8), limit(1.0, 1.5);
  for (int draw = 0; draw < 20; ++draw) {
    const int n = 2 + draw % 3;  // 2..4 variables
    Eigen::VectorXd c(n);
    for (int j = 0; j < n; ++j) c[j] = centre(rng);
    ProjectionProblem problem(c, limit(rng));
    GlobalVerificationOptions options;
    options.samples = 512;
    options.seed = rng();
    // The analytic optimum on the line has g ~ 1e-16: feasible at this tolerance, and a sample
    // outside the line by up to the tolerance could only gain ~1e-12 (the gradient is < 1).
    options.constraint_tolerance = 1e-12;
    const GlobalVerificationSummary s = VerifyGlobalOptimum(problem, problem.Optimum(), options);
    EXPECT_EQ(s.verdict, VerificationVerdict::kOptimizerBest) << s.BriefReport();
    EXPECT_TRUE(s.optimizer.feasible);
    EXPECT_NEAR(s.optimizer.objective, problem.OptimalObjective(), 1e-14);
    EXPECT_LE(s.relative_gap, 1e-11) << s.BriefReport();  // no sample better than f*
    EXPECT_GT(s.feasible_samples, 0);
    EXPECT_EQ(s.non_finite_samples, 0);
    EXPECT_EQ(s.samples, 512);
    EXPECT_EQ(s.dimension, n);
    // A 512-point sample comes close: within 15 % of f* (the worst 4-d draw needs ~10 %).
    EXPECT_GT(s.relative_gap, -0.15) << s.BriefReport();
    // The best sample really is feasible and its objective is the problem's at its x.
    ASSERT_EQ(s.best_sample.x.size(), n);
    EXPECT_LE(problem.Constraints(s.best_sample.x)[0], options.constraint_tolerance);
    EXPECT_EQ(problem.Objective(s.best_sample.x), s.best_sample.objective);
  }
}

TEST(GlobalVerificationTest, LocalOptimizerStartedInTheWrongWellIsReportedAsSampleBetter) {
  DoubleWellProblem problem;
  OptimizerOptions options;
  options.num_starts = 1;
  options.max_evaluations = 200;
  NLoptOptions nlopt;
  nlopt.global_algorithm = "none";  // local only, from the initial point in the shallow well
  nlopt.local_algorithm = "COBYLA";
  const OptimizationSummary run = MakeOptimizer("nlopt", options, nlopt)->Minimize(problem);
  ASSERT_EQ(run.x.size(), 2);
  ASSERT_LT((run.x - Eigen::Vector2d(0.2, 0.2)).norm(), 0.01) << run.BriefReport();
  GlobalVerificationOptions verify;
  verify.samples = 256;
  const GlobalVerificationSummary s = VerifyGlobalOptimum(problem, run.x, verify);
  EXPECT_EQ(s.verdict, VerificationVerdict::kSampleBetter) << s.BriefReport();
  // f(a) ~ 1, the best sample lies in the deep well: f < 1, within 0.118 of b.
  EXPECT_GT(s.relative_gap, verify.objective_tolerance);
  EXPECT_LT((s.best_sample.x - Eigen::Vector2d(0.8, 0.8)).norm(), 0.118);
  EXPECT_EQ(s.feasible_samples, 256);  // unconstrained: every sample is feasible
}

TEST(GlobalVerificationTest, SameSeedGivesTheSameResultAnotherSeedAnotherSample) {
  DoubleWellProblem problem;
  GlobalVerificationOptions options;
  options.samples = 300;
  options.seed = 5;
  const Eigen::Vector2d optimum(0.8, 0.8);
  const GlobalVerificationSummary a = VerifyGlobalOptimum(problem, optimum, options);
  const GlobalVerificationSummary b = VerifyGlobalOptimum(problem, optimum, options);
  EXPECT_EQ((a.best_sample.x - b.best_sample.x).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.best_sample.objective, b.best_sample.objective);
  EXPECT_EQ(a.relative_gap, b.relative_gap);
  EXPECT_EQ(a.feasible_samples, b.feasible_samples);
  EXPECT_EQ(a.verdict, b.verdict);
  options.seed = 6;
  const GlobalVerificationSummary c = VerifyGlobalOptimum(problem, optimum, options);
  EXPECT_GT((a.best_sample.x - c.best_sample.x).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.verdict, VerificationVerdict::kOptimizerBest);  // b is the global minimum
}

TEST(GlobalVerificationTest, FeasibilityIsTheOptimizersConstraintTolerance) {
  GlobalVerificationOptions options;
  options.samples = 64;
  options.constraint_tolerance = 1e-6;
  {  // violation half the tolerance: feasible, like the optimizer's own test
    ConstantConstraintProblem problem(0.5e-6);
    const GlobalVerificationSummary s =
        VerifyGlobalOptimum(problem, Eigen::Vector2d(0.0, 0.5), options);
    EXPECT_EQ(s.feasible_samples, 64);
    EXPECT_TRUE(s.optimizer.feasible);
    EXPECT_EQ(s.verdict, VerificationVerdict::kOptimizerBest);  // x_0 = 0 is the minimum
    EXPECT_DOUBLE_EQ(s.constraint_tolerance, 1e-6);
  }
  {  // twice the tolerance: nothing is feasible, and the verdict says so
    ConstantConstraintProblem problem(2e-6);
    const GlobalVerificationSummary s =
        VerifyGlobalOptimum(problem, Eigen::Vector2d(0.0, 0.5), options);
    EXPECT_EQ(s.feasible_samples, 0);
    EXPECT_FALSE(s.optimizer.feasible);
    EXPECT_EQ(s.verdict, VerificationVerdict::kNoFeasiblePoint);
    EXPECT_TRUE(std::isnan(s.relative_gap));
    EXPECT_EQ(s.best_sample.x.size(), 0);
  }
  {  // the optimizer's point infeasible (x_0 < 0.5), samples with x_0 >= 0.5 feasible
    ConstantConstraintProblem problem(0.0, 0.5);
    const GlobalVerificationSummary s =
        VerifyGlobalOptimum(problem, Eigen::Vector2d(0.2, 0.5), options);
    EXPECT_FALSE(s.optimizer.feasible);
    EXPECT_EQ(s.feasible_samples, 32);  // exactly half the strata of x_0
    EXPECT_EQ(s.verdict, VerificationVerdict::kSampleBetter);
    EXPECT_GE(s.best_sample.x[0], 0.5);
  }
}

TEST(GlobalVerificationTest, ObjectiveToleranceDecidesTheVerdict) {
  // The optimizer's point at x_0 = 0.03 (f = 1.03); a 64-point sample has one x_0 in [0, 1/64),
  // f < 1.0157: better by 1.4..2.9 %. With a 10 % tolerance that is no finding, with 0 it is.
  ConstantConstraintProblem problem(0.0);
  GlobalVerificationOptions options;
  options.samples = 64;
  options.objective_tolerance = 0.1;
  const Eigen::Vector2d point(0.03, 0.5);
  EXPECT_EQ(VerifyGlobalOptimum(problem, point, options).verdict,
            VerificationVerdict::kOptimizerBest);
  options.objective_tolerance = 0.0;
  const GlobalVerificationSummary s = VerifyGlobalOptimum(problem, point, options);
  ASSERT_LT(s.best_sample.x[0], 0.03);  // one sample in [0, 1/64) < 0.03
  EXPECT_EQ(s.verdict, VerificationVerdict::kSampleBetter);
}

TEST(GlobalVerificationTest, LandscapeIsTheProblemOnTheGridWithTheOtherCoordinatesAtTheCentre) {
  Eigen::VectorXd c(3);
  c << 0.7, 0.6, 0.3;
  ProjectionProblem problem(c, 1.0);
  const Eigen::VectorXd centre = problem.Optimum();
  const double tolerance = 1e-9;
  const Landscape l = ComputeLandscape(problem, centre, 0, 1, 9, tolerance);
  ASSERT_EQ(l.objective.rows(), 9);
  ASSERT_EQ(l.objective.cols(), 9);
  EXPECT_EQ(l.a_values.front(), 0.0);
  EXPECT_EQ(l.a_values.back(), 1.0);
  EXPECT_EQ(l.b_values[4], 0.5);
  int feasible = 0;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      Eigen::VectorXd x = centre;  // third coordinate held at the centre
      x[0] = l.a_values[i];
      x[1] = l.b_values[j];
      EXPECT_EQ(l.objective(i, j), problem.Objective(x));
      const bool inside = x[0] + x[1] - 1.0 <= tolerance;
      EXPECT_EQ(l.Feasible(i, j), inside) << i << "," << j;
      feasible += inside ? 1 : 0;
    }
  }
  EXPECT_EQ(feasible, 45);  // i + j <= 8 on the 9 x 9 grid of [0, 1]^2
  EXPECT_THROW(ComputeLandscape(problem, centre, 1, 1, 9, tolerance), ContractError);
  EXPECT_THROW(ComputeLandscape(problem, centre, 0, 3, 9, tolerance), ContractError);
  EXPECT_THROW(ComputeLandscape(problem, centre, 0, 1, 1, tolerance), ContractError);
}

TEST(GlobalVerificationTest, VerdictRuleCoversEveryCase) {
  VerifiedPoint feasible;
  feasible.objective = 2.0;
  feasible.feasible = true;
  VerifiedPoint infeasible = feasible;
  infeasible.feasible = false;
  const double none = std::nan("");
  const double tolerance = 1e-3;
  // Better by 1 %: a finding; by 0.05 %: within the tolerance; worse: the optimizer's.
  VerdictAndGap v = JudgeAgainstOptimizer(feasible, 1.98, tolerance);
  EXPECT_EQ(v.verdict, VerificationVerdict::kSampleBetter);
  EXPECT_NEAR(v.relative_gap, 0.01, 1e-15);
  v = JudgeAgainstOptimizer(feasible, 1.999, tolerance);
  EXPECT_EQ(v.verdict, VerificationVerdict::kOptimizerBest);
  EXPECT_NEAR(v.relative_gap, 5e-4, 1e-15);
  v = JudgeAgainstOptimizer(feasible, 3.0, tolerance);
  EXPECT_EQ(v.verdict, VerificationVerdict::kOptimizerBest);
  EXPECT_DOUBLE_EQ(v.relative_gap, -0.5);
  v = JudgeAgainstOptimizer(feasible, none, tolerance);
  EXPECT_EQ(v.verdict, VerificationVerdict::kOptimizerBest);
  EXPECT_TRUE(std::isnan(v.relative_gap));
  v = JudgeAgainstOptimizer(infeasible, 5.0, tolerance);  // feasible where the optimizer is not
  EXPECT_EQ(v.verdict, VerificationVerdict::kSampleBetter);
  EXPECT_TRUE(std::isnan(v.relative_gap));
  v = JudgeAgainstOptimizer(infeasible, none, tolerance);
  EXPECT_EQ(v.verdict, VerificationVerdict::kNoFeasiblePoint);
}

TEST(GlobalVerificationTest, LandscapeBestFeasibleIsTheSmallestFeasibleGridValue) {
  Eigen::VectorXd c(2);
  c << 0.9, 0.9;
  ProjectionProblem problem(c, 1.0);
  const Landscape l = ComputeLandscape(problem, problem.Optimum(), 0, 1, 11, 1e-9);
  double best = std::numeric_limits<double>::infinity();
  int feasible = 0;
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 11; ++j) {
      if (l.a_values[i] + l.b_values[j] - 1.0 > 1e-9) continue;
      ++feasible;
      best = std::min(best, problem.Objective(Eigen::Vector2d(l.a_values[i], l.b_values[j])));
    }
  }
  EXPECT_EQ(l.FeasibleCount(), feasible);
  EXPECT_EQ(l.BestFeasibleObjective(), best);
  // On the grid the optimum (0.5, 0.5) is a grid point: the best feasible value is f* = 1.32.
  EXPECT_NEAR(best, problem.OptimalObjective(), 1e-12);
  ConstantConstraintProblem nothing_feasible(1.0);
  EXPECT_TRUE(
      std::isnan(ComputeLandscape(nothing_feasible, Eigen::Vector2d(0.5, 0.5), 0, 1, 4, 1e-6)
                     .BestFeasibleObjective()));
}

TEST(GlobalVerificationTest, InvalidOptionsAreRefusedNamingTheField) {
  const auto message = [](GlobalVerificationOptions o) {
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    return error;
  };
  GlobalVerificationOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.samples = 0;
  EXPECT_NE(message(o).find("samples = 0"), std::string::npos);
  o.samples = -3;
  EXPECT_NE(message(o).find("samples = -3"), std::string::npos);
  o.samples = 100001;
  EXPECT_NE(message(o).find("samples = 100001"), std::string::npos);
  o = {};
  o.objective_tolerance = 1.0;
  EXPECT_NE(message(o).find("objective_tolerance"), std::string::npos);
  o.objective_tolerance = std::nan("");
  EXPECT_NE(message(o).find("objective_tolerance"), std::string::npos);
  o = {};
  o.constraint_tolerance = -1e-6;
  EXPECT_NE(message(o).find("constraint_tolerance"), std::string::npos);
  // Invalid options and a point of the wrong size are contract errors of the call.
  DoubleWellProblem problem;
  o = {};
  o.samples = 0;
  EXPECT_THROW(VerifyGlobalOptimum(problem, Eigen::Vector2d(0.5, 0.5), o), ContractError);
  EXPECT_THROW(VerifyGlobalOptimum(problem, Eigen::Vector3d(0.5, 0.5, 0.5), {}), ContractError);
}

}  // namespace
}  // namespace frlq
