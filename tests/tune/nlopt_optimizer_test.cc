#include "tune/nlopt_optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "testing/optimization_problems.h"

namespace frlq {
namespace {

using testing::Hs35Problem;
using testing::InfeasibleProblem;
using testing::RosenbrockProblem;
using testing::SampledDiskProblem;
using testing::ThrowingProblem;

// COBYLA polishing with xtol_rel 1e-8 reaches the analytic optimum to ~1e-6 in
// x on these well-conditioned problems; Rosenbrock's curved valley makes x1, x2
// converge like sqrt of the f accuracy, so x is checked to 1e-3 and f to 1e-6.
constexpr double kObjectiveTolerance = 1e-6;
constexpr double kPointTolerance = 1e-3;

OptimizerOptions TightOptions() {
  OptimizerOptions options;
  options.x_relative_tolerance = 1e-8;
  options.f_relative_tolerance = 1e-12;
  options.seed = 42;
  return options;
}

void Print(const OptimizationSummary& summary) {
  // Numbers for the report; gtest shows them with
  // --gtest_also_run_disabled_tests too.
  std::cout << summary.BriefReport() << "\n";
}

// Unconstrained problems polish with BOBYQA: COBYLA's linear models crawl along
// Rosenbrock's curved valley (2000 evaluations leave f ~ 1e-2), BOBYQA's
// quadratic models do not.
NLoptOptions UnconstrainedNLoptOptions() {
  NLoptOptions nlopt;
  nlopt.local_algorithm = "BOBYQA";
  return nlopt;
}

TEST(NLoptOptimizerTest, RosenbrockIsresThenBobyqaReachesTheAnalyticMinimum) {
  RosenbrockProblem problem(/*with_gradients=*/false);
  NLoptOptimizer optimizer(TightOptions(), UnconstrainedNLoptOptions());
  const OptimizationSummary summary = optimizer.Minimize(problem);
  Print(summary);
  EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
  EXPECT_TRUE(summary.IsUsable());
  EXPECT_LT(summary.objective, kObjectiveTolerance);
  EXPECT_NEAR(summary.x[0], 1.0, kPointTolerance);
  EXPECT_NEAR(summary.x[1], 1.0, kPointTolerance);
  EXPECT_EQ(summary.backend, "nlopt");
  EXPECT_EQ(summary.algorithm, "ISRES+BOBYQA");
}

TEST(NLoptOptimizerTest, Hs35WithActiveConstraintReachesTheKnownOptimum) {
  Hs35Problem problem(/*with_gradients=*/false);
  NLoptOptimizer optimizer(TightOptions(), NLoptOptions());
  const OptimizationSummary summary = optimizer.Minimize(problem);
  Print(summary);
  EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
  EXPECT_TRUE(summary.feasible);
  EXPECT_NEAR(summary.objective, Hs35Problem::OptimalObjective(), kObjectiveTolerance);
  EXPECT_LT((summary.x - Hs35Problem::Solution()).cwiseAbs().maxCoeff(), kPointTolerance);
  EXPECT_LE(summary.max_constraint_violation, OptimizerOptions().constraint_tolerance);
}

TEST(NLoptOptimizerTest, AuglagWrappedAlgorithmsSolveHs35) {
  struct Case {
    const char* global;
    const char* local;
    const char* algorithm;
  };
  for (const Case& c : {Case{"DIRECT_L", "COBYLA", "AUGLAG(DIRECT_L)+COBYLA"},
                        Case{"CRS2_LM", "BOBYQA", "AUGLAG(CRS2_LM)+AUGLAG(BOBYQA)"},
                        Case{"none", "SBPLX", "AUGLAG(SBPLX)"}}) {
    Hs35Problem problem(/*with_gradients=*/false);
    NLoptOptions nlopt;
    nlopt.global_algorithm = c.global;
    nlopt.local_algorithm = c.local;
    NLoptOptimizer optimizer(TightOptions(), nlopt);
    const OptimizationSummary summary = optimizer.Minimize(problem);
    Print(summary);
    EXPECT_EQ(summary.algorithm, c.algorithm);
    EXPECT_TRUE(summary.IsUsable()) << summary.FullReport();
    // AUGLAG's penalty iterations converge less tightly than COBYLA: 1e-4 in f.
    constexpr double kAuglagObjectiveTolerance = 1e-4;
    EXPECT_NEAR(summary.objective, Hs35Problem::OptimalObjective(), kAuglagObjectiveTolerance)
        << c.algorithm;
  }
}

TEST(NLoptOptimizerTest, ThousandSampledConstraintsReachTheAnalyticOptimum) {
  SampledDiskProblem problem;
  NLoptOptions nlopt;
  nlopt.global_algorithm = "none";  // the problem is convex: local polish only
  NLoptOptimizer optimizer(TightOptions(), nlopt);
  const OptimizationSummary summary = optimizer.Minimize(problem);
  Print(summary);
  EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
  EXPECT_NEAR(summary.objective, SampledDiskProblem::OptimalObjective(), kObjectiveTolerance);
  // The objective and the constraints are requested separately by NLopt but
  // evaluated once.
  EXPECT_EQ(problem.evaluate_calls, summary.num_evaluations);
  EXPECT_GE(summary.num_objective_requests + summary.num_constraint_requests,
            2 * summary.num_evaluations - 2);
}

TEST(NLoptOptimizerTest, ThrowingCallbackIsReportedAsCallbackError) {
  for (const char* global : {"ISRES", "DIRECT_L", "none"}) {
    Hs35Problem inner(/*with_gradients=*/false);
    ThrowingProblem problem(inner, /*throw_at=*/25, "simulation diverged");
    NLoptOptions nlopt;
    nlopt.global_algorithm = global;
    OptimizerOptions options = TightOptions();
    options.num_starts = 3;
    NLoptOptimizer optimizer(options, nlopt);
    const OptimizationSummary summary = optimizer.Minimize(problem);
    EXPECT_EQ(summary.termination, TerminationType::kCallbackError) << global;
    EXPECT_NE(summary.message.find("simulation diverged"), std::string::npos) << summary.message;
    EXPECT_EQ(summary.num_evaluations,
              24);  // the 25th threw; nothing after it was evaluated
    EXPECT_EQ(problem.calls, 25);
    EXPECT_EQ(summary.starts.size(), 1u);  // the remaining starts were not run
    EXPECT_EQ(summary.backend_status.name, "NLOPT_FORCED_STOP") << global;
    EXPECT_FALSE(summary.IsUsable());
  }
}

TEST(NLoptOptimizerTest, SameSeedGivesIdenticalResultsAndDifferentSeedsDifferentStarts) {
  OptimizerOptions options = TightOptions();
  options.num_starts = 3;
  NLoptOptions nlopt;
  nlopt.global_max_evaluations = 500;
  const auto run = [&](std::uint64_t seed) {
    options.seed = seed;
    Hs35Problem problem(/*with_gradients=*/false);
    return NLoptOptimizer(options, nlopt).Minimize(problem);
  };
  const OptimizationSummary a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.starts.size(), 3u);
  EXPECT_EQ(a.x, b.x);  // bitwise identical
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.num_evaluations, b.num_evaluations);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.starts[k].seed, b.starts[k].seed);
    EXPECT_EQ(a.starts[k].x, b.starts[k].x);
    EXPECT_EQ(a.starts[k].evaluations, b.starts[k].evaluations);
  }
  EXPECT_EQ(a.starts[0].start_point,
            c.starts[0].start_point);  // start 0 = initial point
  EXPECT_NE(a.starts[1].start_point, c.starts[1].start_point);
  EXPECT_NE(a.starts[0].seed, c.starts[0].seed);
  // ISRES is stochastic: another seed gives another evaluation sequence.
  EXPECT_NE(a.starts[0].evaluations == c.starts[0].evaluations && a.starts[0].x == c.starts[0].x,
            true);
}

TEST(NLoptOptimizerTest, InfeasibleProblemIsReportedAsInfeasible) {
  InfeasibleProblem problem;
  NLoptOptimizer optimizer(TightOptions(), NLoptOptions());
  const OptimizationSummary summary = optimizer.Minimize(problem);
  Print(summary);
  EXPECT_EQ(summary.termination, TerminationType::kInfeasible) << summary.FullReport();
  EXPECT_FALSE(summary.feasible);
  EXPECT_FALSE(summary.IsUsable());
  // The least violating point is x = (1, 1), where both constraints are
  // violated by exactly 1 (2a² - 1 = 3 - 2a at a = 1 on the diagonal).
  EXPECT_GT(summary.max_constraint_violation, 0.9);
}

TEST(NLoptOptimizerTest, EvaluationBudgetIsRespected) {
  RosenbrockProblem problem(/*with_gradients=*/false);
  OptimizerOptions options = TightOptions();
  options.max_evaluations = 300;
  options.num_starts = 4;
  NLoptOptimizer optimizer(options, NLoptOptions());
  const OptimizationSummary summary = optimizer.Minimize(problem);
  EXPECT_EQ(summary.termination, TerminationType::kMaxEvaluations) << summary.FullReport();
  EXPECT_LE(summary.num_evaluations, 300);
  EXPECT_TRUE(summary.feasible);
  EXPECT_EQ(summary.starts.size(), 1u);
}

TEST(NLoptOptimizerTest, GlobalAlgorithmsNeedFiniteBounds) {
  class Unbounded : public RosenbrockProblem {
   public:
    Eigen::VectorXd upper_bounds() const override {
      return Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    }
  } problem;
  const OptimizationSummary summary =
      NLoptOptimizer(TightOptions(), NLoptOptions()).Minimize(problem);
  EXPECT_EQ(summary.termination, TerminationType::kInvalidProblem);
  EXPECT_NE(summary.message.find("finite bounds"), std::string::npos) << summary.message;
  NLoptOptions local_only = UnconstrainedNLoptOptions();
  local_only.global_algorithm = "none";
  const OptimizationSummary local = NLoptOptimizer(TightOptions(), local_only).Minimize(problem);
  EXPECT_EQ(local.termination, TerminationType::kConverged) << local.FullReport();
}

// The gradient-based local algorithms take the constraints themselves, with the problem's
// gradients or, without them, finite differences through the evaluator: each reaches HS35's
// known optimum from the initial point alone (no global stage) on its own tolerance test.
TEST(NLoptOptimizerTest, GradientBasedLocalAlgorithmsSolveHs35WithAndWithoutGradients) {
  for (const char* local : {"SLSQP", "MMA", "CCSAQ"}) {
    for (const bool with_gradients : {true, false}) {
      Hs35Problem problem(with_gradients);
      NLoptOptions nlopt;
      nlopt.global_algorithm = "none";
      nlopt.local_algorithm = local;
      NLoptOptimizer optimizer(TightOptions(), nlopt);
      const OptimizationSummary summary = optimizer.Minimize(problem);
      Print(summary);
      const std::string what = std::string(local) + (with_gradients ? " exact" : " fd");
      EXPECT_EQ(summary.termination, TerminationType::kConverged) << what << summary.FullReport();
      EXPECT_NEAR(summary.objective, Hs35Problem::OptimalObjective(), kObjectiveTolerance) << what;
      EXPECT_LT((summary.x - Hs35Problem::Solution()).cwiseAbs().maxCoeff(), kPointTolerance)
          << what;
      EXPECT_GT(summary.num_gradient_evaluations, 0) << what;
      EXPECT_NE(summary.algorithm.find(with_gradients ? "(exact gradients)"
                                                      : "(finite-difference gradients)"),
                std::string::npos)
          << summary.algorithm;
    }
  }
}

}  // namespace
}  // namespace frlq
