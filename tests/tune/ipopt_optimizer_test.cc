#include "tune/ipopt_optimizer.h"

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

// Ipopt with tol 1e-8 solves these smooth problems to ~1e-8 in the KKT error;
// with finite-difference gradients (error ~1e-10) the same holds. 1e-6 in f and
// 1e-4 in x leave room for Rosenbrock's ill-conditioning (x error ~ sqrt(f
// error / curvature)).
constexpr double kObjectiveTolerance = 1e-6;
constexpr double kPointTolerance = 1e-4;

void Print(const OptimizationSummary& summary) { std::cout << summary.BriefReport() << "\n"; }

TEST(IpoptOptimizerTest, RosenbrockReachesTheAnalyticMinimumWithAndWithoutGradients) {
  for (bool with_gradients : {true, false}) {
    RosenbrockProblem problem(with_gradients);
    IpoptOptimizer optimizer{OptimizerOptions(), IpoptOptions()};
    const OptimizationSummary summary = optimizer.Minimize(problem);
    Print(summary);
    EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
    EXPECT_EQ(summary.backend_status.name, "Solve_Succeeded");
    EXPECT_LT(summary.objective, kObjectiveTolerance);
    EXPECT_NEAR(summary.x[0], 1.0, kPointTolerance);
    EXPECT_NEAR(summary.x[1], 1.0, kPointTolerance);
    EXPECT_GT(summary.num_iterations, 0);
    EXPECT_GT(summary.num_gradient_evaluations, 0);
  }
}

TEST(IpoptOptimizerTest, Hs35ReachesTheKnownOptimumWithAndWithoutGradients) {
  for (bool with_gradients : {true, false}) {
    Hs35Problem problem(with_gradients);
    IpoptOptimizer optimizer{OptimizerOptions(), IpoptOptions()};
    const OptimizationSummary summary = optimizer.Minimize(problem);
    Print(summary);
    EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
    EXPECT_TRUE(summary.feasible);
    EXPECT_NEAR(summary.objective, Hs35Problem::OptimalObjective(), kObjectiveTolerance);
    EXPECT_LT((summary.x - Hs35Problem::Solution()).cwiseAbs().maxCoeff(), kPointTolerance);
  }
}

TEST(IpoptOptimizerTest, ThousandSampledConstraintsWithFiniteDifferences) {
  SampledDiskProblem problem;
  IpoptOptimizer optimizer{OptimizerOptions(), IpoptOptions()};
  const OptimizationSummary summary = optimizer.Minimize(problem);
  Print(summary);
  EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
  EXPECT_NEAR(summary.objective, SampledDiskProblem::OptimalObjective(), kObjectiveTolerance);
  // One Evaluate() per distinct point: objective, constraints and the
  // finite-difference Jacobian of both share evaluations (4 per gradient set
  // for n = 2 central differences).
  EXPECT_EQ(problem.evaluate_calls, summary.num_evaluations);
  EXPECT_LE(summary.num_evaluations,
            summary.num_objective_requests + 4 * summary.num_gradient_evaluations + 1);
}

TEST(IpoptOptimizerTest, ThrowingCallbackIsReportedAsCallbackError) {
  using Where = ThrowingProblem::Where;
  for (Where where : {Where::kEvaluate, Where::kGradient}) {
    Hs35Problem inner(/*with_gradients=*/true);
    ThrowingProblem problem(inner, /*throw_at=*/5, "model matrix not finite", where);
    OptimizerOptions options;
    options.num_starts = 3;
    IpoptOptimizer optimizer(options, IpoptOptions());
    const OptimizationSummary summary = optimizer.Minimize(problem);
    EXPECT_EQ(summary.termination, TerminationType::kCallbackError) << summary.FullReport();
    EXPECT_NE(summary.message.find("model matrix not finite"), std::string::npos)
        << summary.message;
    // Ipopt's own status depends on where it noticed the failure:
    // User_Requested_Stop from the intermediate callback, or
    // Invalid_Number_Detected when the very first evaluation failed.
    EXPECT_TRUE(summary.backend_status.name == "User_Requested_Stop" ||
                summary.backend_status.name == "Invalid_Number_Detected")
        << summary.FullReport();
    EXPECT_EQ(summary.starts.size(), 1u);
    if (where == Where::kEvaluate) {
      EXPECT_EQ(problem.calls, 5);  // nothing evaluated after the throw
      EXPECT_EQ(summary.num_evaluations, 4);
    }
  }
}

TEST(IpoptOptimizerTest, InfeasibleProblemIsReportedAsInfeasible) {
  InfeasibleProblem problem;
  IpoptOptimizer optimizer{OptimizerOptions(), IpoptOptions()};
  const OptimizationSummary summary = optimizer.Minimize(problem);
  Print(summary);
  EXPECT_EQ(summary.termination, TerminationType::kInfeasible) << summary.FullReport();
  EXPECT_FALSE(summary.feasible);
  EXPECT_FALSE(summary.IsUsable());
}

TEST(IpoptOptimizerTest, MultiStartIsReproducible) {
  OptimizerOptions options;
  options.num_starts = 4;
  options.seed = 11;
  const auto run = [&](std::uint64_t seed) {
    options.seed = seed;
    RosenbrockProblem problem(/*with_gradients=*/false);
    return IpoptOptimizer(options, IpoptOptions()).Minimize(problem);
  };
  const OptimizationSummary a = run(11), b = run(11), c = run(12);
  ASSERT_EQ(a.starts.size(), 4u);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.num_evaluations, b.num_evaluations);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(a.starts[k].x, b.starts[k].x);
  EXPECT_NE(a.starts[2].start_point, c.starts[2].start_point);
  for (const StartResult& start : a.starts) {
    EXPECT_TRUE((start.start_point.array() >= -2.0).all() &&
                (start.start_point.array() <= 2.0).all());
  }
  EXPECT_TRUE(a.IsUsable());
}

TEST(IpoptOptimizerTest, EvaluationBudgetStopsIpopt) {
  RosenbrockProblem problem(/*with_gradients=*/false);
  OptimizerOptions options;
  options.max_evaluations = 40;
  const OptimizationSummary summary = IpoptOptimizer(options, IpoptOptions()).Minimize(problem);
  EXPECT_EQ(summary.termination, TerminationType::kMaxEvaluations) << summary.FullReport();
  EXPECT_LE(summary.num_evaluations, 40);
  IpoptOptions few_iterations;
  few_iterations.max_iter = 3;
  RosenbrockProblem again(/*with_gradients=*/true);
  const OptimizationSummary limited =
      IpoptOptimizer(OptimizerOptions(), few_iterations).Minimize(again);
  EXPECT_EQ(limited.termination, TerminationType::kMaxEvaluations) << limited.FullReport();
  EXPECT_EQ(limited.backend_status.name, "Maximum_Iterations_Exceeded");
}

}  // namespace
}  // namespace frlq
