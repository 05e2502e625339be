// Internal machinery shared by the optimizer adapters (not for use outside
// src/tune/*optimizer*): ProblemEvaluator wraps the user's problem for one
// Minimize() call (evaluation cache by x, counts, budgets, best-point tracking,
// history, throttled progress, exception capture), and RunMultiStart() runs a
// backend's per-start function over the multi-start points.
#pragma once

#include <Eigen/Dense>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "tune/finite_difference.h"
#include "tune/optimizer_options.h"
#include "tune/optimizer_problem.h"
#include "tune/optimizer_summary.h"

namespace frlq::internal {

/// Why the evaluator refuses further evaluations.
enum class StopReason { kNone, kMaxEvaluations, kMaxTime, kCallbackError };

struct GradientEvaluation {
  Eigen::VectorXd objective_gradient;   ///< size n
  Eigen::MatrixXd constraint_jacobian;  ///< m×n
};

/// Best point of a set of evaluations: the best feasible one, else the least
/// violating one.
struct BestPoint {
  Eigen::VectorXd x;
  double objective = std::numeric_limits<double>::quiet_NaN();
  double violation = std::numeric_limits<double>::infinity();
  bool feasible = false;
  bool empty() const { return x.size() == 0; }
};

class ProblemEvaluator {
 public:
  ProblemEvaluator(OptimizationProblem& problem, const OptimizerOptions& options,
                   std::string backend);

  int num_variables() const { return n_; }
  int num_constraints() const { return m_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  OptimizationProblem& problem() { return problem_; }

  /// Objective and constraints at x, from the cache when x equals the last
  /// evaluated point. Returns nullptr (and evaluates nothing) once a stop was
  /// requested or a budget is used up, and when the problem throws (the message
  /// is kept; stop_reason() = kCallbackError).
  const ProblemEvaluation* Evaluate(const Eigen::VectorXd& x);
  /// Objective gradient and constraint Jacobian at x (analytic when the problem
  /// has them, else finite differences through Evaluate()). Cached by x.
  /// nullptr as for Evaluate().
  const GradientEvaluation* Gradients(const Eigen::VectorXd& x);

  void CountObjectiveRequest() { ++num_objective_requests_; }
  void CountConstraintRequest() { ++num_constraint_requests_; }
  /// Backend iteration counter (Ipopt's intermediate callback); also checks
  /// time and progress.
  void SetIterations(std::int64_t iterations_in_start);

  /// Marks a stop for `reason` (first reason wins) with `message`.
  void RequestStop(StopReason reason, const std::string& message);
  bool StopRequested() const { return stop_reason_ != StopReason::kNone; }
  StopReason stop_reason() const { return stop_reason_; }
  const std::string& stop_message() const { return stop_message_; }

  /// Starts a new multi-start start: resets the per-start best point and
  /// counters.
  void BeginStart(int start_index);
  const BestPoint& start_best() const { return start_best_; }
  const BestPoint& overall_best() const { return overall_best_; }
  std::int64_t start_evaluations() const { return num_evaluations_ - start_first_evaluation_; }
  std::int64_t start_iterations() const { return start_iterations_; }
  std::int64_t remaining_evaluations() const;
  double remaining_time_s() const;  ///< +inf without a time limit
  double ElapsedSeconds() const;

  /// Fills the counts, wall time, best point and history of summary.
  void FillSummary(OptimizationSummary* summary) const;
  /// Calls the progress callback now (ignoring the throttle).
  void ReportProgress();

 private:
  void Record(const Eigen::VectorXd& x, const ProblemEvaluation& evaluation);
  void MaybeReportProgress();
  bool CheckBudgets();

  OptimizationProblem& problem_;
  const OptimizerOptions& options_;
  std::string backend_;
  int n_ = 0, m_ = 0;
  Eigen::VectorXd lower_, upper_;
  std::chrono::steady_clock::time_point start_time_;
  double last_progress_s_ = -1.0;

  bool has_cached_evaluation_ = false;
  Eigen::VectorXd cached_x_;
  ProblemEvaluation cached_evaluation_;
  bool has_cached_gradients_ = false;
  Eigen::VectorXd cached_gradient_x_;
  GradientEvaluation cached_gradients_;

  StopReason stop_reason_ = StopReason::kNone;
  std::string stop_message_;

  int start_index_ = 0;
  std::int64_t start_first_evaluation_ = 0;
  std::int64_t start_iterations_ = 0;
  std::int64_t iterations_before_start_ = 0;
  BestPoint start_best_, overall_best_;

  std::int64_t num_evaluations_ = 0;
  std::int64_t num_objective_requests_ = 0;
  std::int64_t num_constraint_requests_ = 0;
  std::int64_t num_gradient_evaluations_ = 0;
  std::vector<HistoryEntry> history_;
};

/// What a backend's per-start function reports; the evaluator holds the rest.
struct StartOutcome {
  TerminationType termination = TerminationType::kFailure;
  BackendStatus backend_status;
  std::string message;
};

using StartFunction = std::function<StartOutcome(const Eigen::VectorXd& start_point,
                                                 std::uint64_t seed, ProblemEvaluator& evaluator)>;

/// Validates the problem (and finite bounds when require_finite_bounds or
/// num_starts > 1), runs `run_start` for every start (stopping early on a
/// callback error or an exhausted budget), and assembles the summary. Never
/// throws for problem or backend failures.
OptimizationSummary RunMultiStart(OptimizationProblem& problem, const OptimizerOptions& options,
                                  const std::string& backend, const std::string& algorithm,
                                  bool require_finite_bounds, const StartFunction& run_start);

}  // namespace frlq::internal
