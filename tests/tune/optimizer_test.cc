// Backend-independent tests: options validation, the factory, problem
// validation, reports, history and progress, and agreement of the two backends
// on the same problems.
#include "tune/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <chrono>
#include <sstream>
#include <thread>

#include "core/input_error.h"
#include "testing/optimization_problems.h"

namespace frlq {
namespace {

using testing::Hs35Problem;
using testing::InfeasibleProblem;
using testing::RosenbrockProblem;
using testing::SampledDiskProblem;

std::string ErrorOf(const OptimizerOptions& options) {
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  return error;
}

TEST(OptimizerOptionsTest, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(OptimizerOptions().IsValid(&error)) << error;
  EXPECT_TRUE(NLoptOptions().IsValid(&error)) << error;
  EXPECT_TRUE(IpoptOptions().IsValid(&error)) << error;
  EXPECT_TRUE(OptimizerOptions().IsValid(nullptr));
}

TEST(OptimizerOptionsTest, MessagesNameFieldValueAndConstraint) {
  OptimizerOptions options;
  options.max_evaluations = 0;
  EXPECT_EQ(ErrorOf(options), "OptimizerOptions.max_evaluations = 0: must be >= 1");
  options = OptimizerOptions();
  options.num_starts = 0;
  EXPECT_EQ(ErrorOf(options), "OptimizerOptions.num_starts = 0: must be in [1, 10000]");
  options = OptimizerOptions();
  options.constraint_tolerance = 0.0;
  EXPECT_EQ(ErrorOf(options), "OptimizerOptions.constraint_tolerance = 0: must be in (0, 1)");
  options = OptimizerOptions();
  options.max_time_s = -1.0;
  EXPECT_NE(ErrorOf(options).find("max_time_s = -1"), std::string::npos);
  options = OptimizerOptions();
  options.f_relative_tolerance = std::nan("");
  EXPECT_NE(ErrorOf(options).find("f_relative_tolerance = nan"), std::string::npos);

  std::string error;
  NLoptOptions nlopt;
  nlopt.global_algorithm = "GA";
  EXPECT_FALSE(nlopt.IsValid(&error));
  EXPECT_EQ(error,
            "NLoptOptions.global_algorithm = GA: must be one of: ISRES, "
            "DIRECT_L, CRS2_LM, none");
  nlopt = NLoptOptions();
  nlopt.global_algorithm = "none";
  nlopt.local_algorithm = "none";
  EXPECT_FALSE(nlopt.IsValid(&error));
  EXPECT_NE(error.find("local_algorithm = none"), std::string::npos) << error;
  nlopt = NLoptOptions();
  nlopt.local_initial_step_fraction = 2.0;
  EXPECT_FALSE(nlopt.IsValid(&error));
  EXPECT_EQ(error, "NLoptOptions.local_initial_step_fraction = 2: must be in (0, 1]");

  IpoptOptions ipopt;
  ipopt.acceptable_tol = 1e-10;  // below tol = 1e-8
  EXPECT_FALSE(ipopt.IsValid(&error));
  EXPECT_EQ(error, "IpoptOptions.acceptable_tol = 1e-10: must be in [tol, 1)");
  ipopt = IpoptOptions();
  ipopt.linear_solver = "ma27";
  EXPECT_FALSE(ipopt.IsValid(&error));
  EXPECT_NE(error.find("linear_solver = ma27"), std::string::npos) << error;
  ipopt = IpoptOptions();
  ipopt.mu_strategy = "probing";
  EXPECT_FALSE(ipopt.IsValid(&error));
  EXPECT_EQ(error, "IpoptOptions.mu_strategy = probing: must be one of: monotone, adaptive");
}

TEST(MakeOptimizerTest, BuildsBothBackendsAndRejectsOthers) {
  EXPECT_EQ(MakeOptimizer("nlopt", OptimizerOptions())->backend(), "nlopt");
  EXPECT_EQ(MakeOptimizer("ipopt", OptimizerOptions())->backend(), "ipopt");
  try {
    MakeOptimizer("snopt", OptimizerOptions());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "optimizer.backend");
    EXPECT_EQ(e.value(), "snopt");
  }
  OptimizerOptions invalid;
  invalid.num_starts = -3;
  EXPECT_THROW(MakeOptimizer("ipopt", invalid), ContractError);
}

TEST(OptimizerTest, InvalidProblemsAreReportedNotThrown) {
  class OutsideStart : public RosenbrockProblem {
   public:
    Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(3.0, 0.0); }
  } outside;
  class WrongConstraintCount : public Hs35Problem {
   public:
    Eigen::VectorXd Constraints(const Eigen::VectorXd&) override {
      return Eigen::VectorXd::Zero(2);
    }
  } wrong_count;
  for (const char* backend : {"nlopt", "ipopt"}) {
    const OptimizationSummary a = MakeOptimizer(backend, OptimizerOptions())->Minimize(outside);
    EXPECT_EQ(a.termination, TerminationType::kInvalidProblem) << backend;
    EXPECT_NE(a.message.find("initial_point()[0] = 3"), std::string::npos) << a.message;
    const OptimizationSummary b = MakeOptimizer(backend, OptimizerOptions())->Minimize(wrong_count);
    EXPECT_EQ(b.termination, TerminationType::kCallbackError) << backend;
    EXPECT_NE(b.message.find("expected num_constraints() = 1"), std::string::npos) << b.message;
  }
}

// The issue requires both backends to agree. NLopt (ISRES global + COBYLA
// polish, derivative free) and Ipopt (interior point, finite-difference
// gradients) are independent methods; both should land on the analytic optimum
// to 1e-6 in f, so they agree to 2e-6 in f and, for these problems with unique,
// well-conditioned minimizers (HS35: strictly convex), to 1e-3 in x.
constexpr double kBackendObjectiveAgreement = 2e-6;
constexpr double kBackendPointAgreement = 1e-3;

TEST(OptimizerTest, BothBackendsAgreeOnHs35AndTheSampledProblem) {
  OptimizerOptions options;
  options.x_relative_tolerance = 1e-8;
  options.f_relative_tolerance = 1e-12;
  {
    Hs35Problem for_nlopt(/*with_gradients=*/false), for_ipopt(/*with_gradients=*/false);
    const OptimizationSummary n = MakeOptimizer("nlopt", options)->Minimize(for_nlopt);
    const OptimizationSummary i = MakeOptimizer("ipopt", options)->Minimize(for_ipopt);
    std::cout << n.BriefReport() << "\n" << i.BriefReport() << "\n";
    ASSERT_TRUE(n.IsUsable() && i.IsUsable()) << n.FullReport() << i.FullReport();
    EXPECT_NEAR(n.objective, i.objective, kBackendObjectiveAgreement);
    EXPECT_LT((n.x - i.x).cwiseAbs().maxCoeff(), kBackendPointAgreement);
  }
  {
    SampledDiskProblem for_nlopt, for_ipopt;
    NLoptOptions local_only;
    local_only.global_algorithm = "none";
    const OptimizationSummary n = MakeOptimizer("nlopt", options, local_only)->Minimize(for_nlopt);
    const OptimizationSummary i = MakeOptimizer("ipopt", options)->Minimize(for_ipopt);
    std::cout << n.BriefReport() << "\n" << i.BriefReport() << "\n";
    ASSERT_TRUE(n.IsUsable() && i.IsUsable()) << n.FullReport() << i.FullReport();
    EXPECT_NEAR(n.objective, i.objective, kBackendObjectiveAgreement);
    // The optimal set is a face of length 2 tan(π/4000) ≈ 1.6e-3; both points
    // must lie on it.
    EXPECT_LT((n.x - i.x).cwiseAbs().maxCoeff(), 1.6e-3);
  }
}

TEST(OptimizerTest, HistoryCsvAndReportsDescribeTheRun) {
  Hs35Problem problem;
  OptimizerOptions options;
  options.num_starts = 2;
  const OptimizationSummary summary = MakeOptimizer("ipopt", options)->Minimize(problem);
  ASSERT_TRUE(summary.IsUsable()) << summary.FullReport();
  ASSERT_EQ(static_cast<std::int64_t>(summary.history.size()), summary.num_evaluations);
  // Property: best_feasible_objective is non-increasing and ends at the
  // summary's objective.
  for (std::size_t k = 1; k < summary.history.size(); ++k) {
    EXPECT_LE(summary.history[k].best_feasible_objective,
              summary.history[k - 1].best_feasible_objective);
    EXPECT_EQ(summary.history[k].evaluation, summary.history[k - 1].evaluation + 1);
  }
  EXPECT_EQ(summary.history.back().best_feasible_objective, summary.objective);
  EXPECT_EQ(summary.history.back().start_index, 1);

  const std::string csv = summary.HistoryCsv();
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "evaluation,start,elapsed_s,objective,constraint_violation,"
            "best_feasible_objective");
  std::int64_t rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, summary.num_evaluations);

  const std::string brief = summary.BriefReport();
  EXPECT_NE(brief.find("CONVERGED"), std::string::npos) << brief;
  EXPECT_EQ(brief.find('\n'), std::string::npos);
  const std::string full = summary.FullReport();
  EXPECT_NE(full.find("Solve_Succeeded"), std::string::npos) << full;
  EXPECT_NE(full.find("start 1 seed"), std::string::npos) << full;
  EXPECT_EQ(summary.starts.size(), 2u);
}

TEST(OptimizerTest, ProgressCallbackIsThrottledAndEndsWithTheFinalCount) {
  RosenbrockProblem problem(/*with_gradients=*/false);
  std::vector<ProgressReport> reports;
  OptimizerOptions options;
  options.progress_interval_s = 3600.0;  // only the first and the final report can pass
  options.max_evaluations = 5000;
  options.progress_callback = [&](const ProgressReport& report) { reports.push_back(report); };
  NLoptOptions nlopt;
  nlopt.local_algorithm = "BOBYQA";
  const OptimizationSummary summary = MakeOptimizer("nlopt", options, nlopt)->Minimize(problem);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports.front().evaluations, 1);
  EXPECT_EQ(reports.back().evaluations, summary.num_evaluations);
  EXPECT_EQ(reports.back().best_feasible_objective, summary.objective);
  EXPECT_GE(reports.back().estimated_remaining_s,
            0.0);  // from the evaluation budget
  const std::string line = FormatProgressLine(reports.back());
  EXPECT_NE(line.find("nlopt start 1/1"), std::string::npos) << line;
  EXPECT_NE(line.find("eval " + std::to_string(summary.num_evaluations)), std::string::npos);
}

TEST(OptimizerTest, ThrowingProgressCallbackStopsTheRun) {
  RosenbrockProblem problem;
  OptimizerOptions options;
  options.progress_callback = [](const ProgressReport&) {
    throw std::runtime_error("stderr closed");
  };
  for (const char* backend : {"nlopt", "ipopt"}) {
    const OptimizationSummary summary = MakeOptimizer(backend, options)->Minimize(problem);
    EXPECT_EQ(summary.termination, TerminationType::kCallbackError) << backend;
    EXPECT_NE(summary.message.find("stderr closed"), std::string::npos) << summary.message;
  }
}

TEST(OptimizerTest, WallClockLimitStopsBothBackends) {
  // Each evaluation sleeps 20 ms, so a 0.3 s limit is reached after at most ~15 evaluations:
  // fewer than either backend needs to converge on Rosenbrock (Ipopt: 45 requests) and far below
  // the evaluation budget; the assertion is on the termination type, not on speed. The limit
  // leaves room for the backends' set-up (Ipopt's took more than 20 ms in the sanitizer build,
  // where a 20 ms limit stopped it before its first evaluation: INFEASIBLE, not MAX_TIME).
  class SlowRosenbrock : public RosenbrockProblem {
   public:
    double Objective(const Eigen::VectorXd& x) override {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return RosenbrockProblem::Objective(x);
    }
  };
  OptimizerOptions options;
  options.max_time_s = 0.3;
  options.max_evaluations = 1000000;
  for (const char* backend : {"nlopt", "ipopt"}) {
    SlowRosenbrock problem;
    const OptimizationSummary summary = MakeOptimizer(backend, options)->Minimize(problem);
    EXPECT_EQ(summary.termination, TerminationType::kMaxTime) << summary.FullReport();
    EXPECT_TRUE(summary.feasible);
    EXPECT_LT(summary.num_evaluations, 1000);
  }
}

// One variable on [-2, 2]: minimize (x - 2)² subject to g(x) = (x² - 1)² + x/2 <= 0. g has a feasible
// basin around x = -1 (g(-1) = -1/2) and, across a ridge (g(0) = 1), a local minimum of the
// violation near x = 0.93 (g ≈ 0.48) that a local algorithm started on the right ends at (the
// objective pulls it further right, away from the ridge). The optimum is the right end of the feasible interval, the root x* ≈ -0.654 of g in (-1, -0.5)
// (found by bisection below: the analytic oracle). The initial point 1.5 lies in the infeasible
// basin, so start 0 always ends there.
class TwoBasinProblem : public OptimizationProblem {
 public:
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 1; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::VectorXd::Constant(1, -2.0); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::VectorXd::Constant(1, 2.0); }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Constant(1, 1.5); }
  std::string name() const override { return "two_basin"; }
  double Objective(const Eigen::VectorXd& x) override { return (x[0] - 2.0) * (x[0] - 2.0); }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override {
    return Eigen::VectorXd::Constant(1, G(x[0]));
  }
  bool HasGradients() const override { return true; }
  Eigen::VectorXd ObjectiveGradient(const Eigen::VectorXd& x) override {
    return Eigen::VectorXd::Constant(1, 2.0 * (x[0] - 2.0));
  }
  Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd& x) override {
    return Eigen::MatrixXd::Constant(1, 1, 4.0 * x[0] * (x[0] * x[0] - 1.0) + 0.5);
  }
  static double G(double x) { return (x * x - 1.0) * (x * x - 1.0) + 0.5 * x; }
  static double Solution() {
    double a = -1.0, b = -0.5;  // G(a) < 0 < G(b)
    for (int i = 0; i < 200; ++i) {
      const double m = 0.5 * (a + b);
      (G(m) <= 0.0 ? a : b) = m;
    }
    return a;
  }
};

// SLSQP on TwoBasinProblem: converges to x* to this (its own tolerance test at 1e-10 in f).
constexpr double kTwoBasinPointTolerance = 1e-6;

OptimizerOptions TwoBasinOptions(int replacement_starts) {
  OptimizerOptions options;
  options.num_starts = 2;
  options.replacement_starts = replacement_starts;
  options.seed = 7;
  return options;
}

NLoptOptions SlsqpOnly() {
  NLoptOptions nlopt;
  nlopt.global_algorithm = "none";
  nlopt.local_algorithm = "SLSQP";
  return nlopt;
}

TEST(OptimizerReplacementStartsTest, FailedStartsAreReportedAndReplacedUntilEnoughConverge) {
  const double solution = TwoBasinProblem::Solution();
  ASSERT_LT(TwoBasinProblem::G(solution), 1e-12);
  // Over 20 seeds: without replacements start 0 always ends infeasible (the problem is built
  // so); with them every run ends with num_starts converged feasible starts at x*, the failed
  // starts kept as they ended, and the first num_starts starts identical to the run without.
  int seeds_with_replacements = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    OptimizerOptions plain = TwoBasinOptions(0), replaced = TwoBasinOptions(10);
    plain.seed = replaced.seed = seed;
    TwoBasinProblem p1, p2;
    const OptimizationSummary a = MakeOptimizer("nlopt", plain, SlsqpOnly())->Minimize(p1);
    const OptimizationSummary b = MakeOptimizer("nlopt", replaced, SlsqpOnly())->Minimize(p2);
    ASSERT_EQ(a.starts.size(), 2u);
    EXPECT_EQ(a.num_replacement_starts, 0);
    EXPECT_EQ(a.starts[0].termination, TerminationType::kInfeasible) << a.FullReport();
    EXPECT_FALSE(a.starts[0].feasible);
    EXPECT_GT(a.starts[0].max_constraint_violation, 0.4) << a.FullReport();  // g ≈ 0.48 there

    EXPECT_EQ(b.num_converged_starts, 2) << "seed " << seed << "\n" << b.FullReport();
    EXPECT_EQ(b.termination, TerminationType::kConverged) << b.FullReport();
    EXPECT_NEAR(b.x[0], solution, kTwoBasinPointTolerance) << b.FullReport();
    EXPECT_EQ(static_cast<int>(b.starts.size()), 2 + b.num_replacement_starts);
    EXPECT_LE(b.num_replacement_starts, 10);
    EXPECT_GE(b.num_replacement_starts, 1);  // start 0 failed
    if (b.num_replacement_starts > 0) ++seeds_with_replacements;
    int failed = 0;
    for (const StartResult& s : b.starts) {
      if (!(s.feasible && s.termination == TerminationType::kConverged)) ++failed;
    }
    // Replacements run only while fewer than num_starts converged: every one replaced a failure.
    EXPECT_EQ(failed, b.num_replacement_starts) << b.FullReport();
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(a.starts[k].seed, b.starts[k].seed);
      EXPECT_EQ(a.starts[k].start_point, b.starts[k].start_point);
      EXPECT_EQ(a.starts[k].x, b.starts[k].x);
    }
    EXPECT_NE(b.FullReport().find("in place of failed ones"), std::string::npos);
  }
  EXPECT_EQ(seeds_with_replacements, 20);
}

TEST(OptimizerReplacementStartsTest, NoneRunWhenEveryStartConvergesAndAtMostTheCapOtherwise) {
  for (const char* backend : {"nlopt", "ipopt"}) {
    OptimizerOptions options;
    options.num_starts = 3;
    options.replacement_starts = 5;
    Hs35Problem hs35;
    const OptimizationSummary good = MakeOptimizer(backend, options, SlsqpOnly())->Minimize(hs35);
    EXPECT_EQ(good.starts.size(), 3u) << backend << "\n" << good.FullReport();
    EXPECT_EQ(good.num_replacement_starts, 0);
    EXPECT_EQ(good.num_converged_starts, 3) << backend << "\n" << good.FullReport();

    InfeasibleProblem infeasible;
    const OptimizationSummary bad =
        MakeOptimizer(backend, options, SlsqpOnly())->Minimize(infeasible);
    EXPECT_EQ(bad.starts.size(), 8u) << backend << "\n" << bad.FullReport();
    EXPECT_EQ(bad.num_replacement_starts, 5);
    // The run's termination is its best start's (INFEASIBLE, or SLSQP's round-off failure).
    EXPECT_FALSE(bad.feasible);
    EXPECT_FALSE(bad.IsUsable()) << bad.FullReport();
    for (const StartResult& s : bad.starts) EXPECT_FALSE(s.feasible);
  }
}

TEST(OptimizerReplacementStartsTest, BudgetStopsReplacementsAndIsReported) {
  OptimizerOptions options;
  options.num_starts = 2;
  options.replacement_starts = 1000;
  options.max_evaluations = 200;
  InfeasibleProblem problem;
  const OptimizationSummary s = MakeOptimizer("nlopt", options, SlsqpOnly())->Minimize(problem);
  EXPECT_LE(s.num_evaluations, 200);
  EXPECT_LT(s.num_replacement_starts, 1000);
  // INFEASIBLE, or SLSQP's round-off failure as the best start's termination: which one depends
  // on the compiler's rounding (clang's sanitizer build ends NUMERICAL_FAILURE, GCC INFEASIBLE).
  // Either way no point is feasible and the run is not usable.
  EXPECT_TRUE(s.termination == TerminationType::kInfeasible ||
              s.termination == TerminationType::kNumericalFailure)
      << s.FullReport();
  EXPECT_FALSE(s.feasible);
  EXPECT_FALSE(s.IsUsable()) << s.FullReport();
  // No start is recorded without an evaluation of its own.
  for (const StartResult& start : s.starts) EXPECT_GT(start.evaluations, 0) << s.FullReport();
  std::string error;
  options.replacement_starts = -1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "OptimizerOptions.replacement_starts = -1: must be in [0, 10000]");
}

}  // namespace
}  // namespace frlq
