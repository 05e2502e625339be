#include "tune/optimizer_evaluator.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <random>

#include "core/input_error.h"

namespace frlq::internal {
namespace {

// An internal signal used to abandon a finite-difference Jacobian when
// Evaluate() refuses.
struct EvaluationRefused {};

// True when candidate (objective f, violation v) beats best. Feasible beats
// infeasible; among feasible points the lower objective wins; among infeasible
// ones the lower violation wins.
bool Better(double f, double v, bool feasible, const BestPoint& best) {
  if (best.empty()) return true;
  if (feasible != best.feasible) return feasible;
  if (feasible) return f < best.objective;
  return v < best.violation;
}

std::string DescribeException(const std::exception_ptr& exception) {
  try {
    std::rethrow_exception(exception);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown exception (not derived from std::exception)";
  }
}

}  // namespace

ProblemEvaluator::ProblemEvaluator(OptimizationProblem& problem, const OptimizerOptions& options,
                                   std::string backend)
    : problem_(problem),
      options_(options),
      backend_(std::move(backend)),
      n_(problem.num_variables()),
      m_(problem.num_constraints()),
      lower_(problem.lower_bounds()),
      upper_(problem.upper_bounds()),
      start_time_(std::chrono::steady_clock::now()) {}

double ProblemEvaluator::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
}

std::int64_t ProblemEvaluator::remaining_evaluations() const {
  return std::max<std::int64_t>(0, options_.max_evaluations - num_evaluations_);
}

double ProblemEvaluator::remaining_time_s() const {
  if (options_.max_time_s <= 0.0) return std::numeric_limits<double>::infinity();
  return std::max(0.0, options_.max_time_s - ElapsedSeconds());
}

void ProblemEvaluator::RequestStop(StopReason reason, const std::string& message) {
  if (stop_reason_ != StopReason::kNone) return;
  stop_reason_ = reason;
  stop_message_ = message;
}

bool ProblemEvaluator::CheckBudgets() {
  if (StopRequested()) return false;
  if (num_evaluations_ >= options_.max_evaluations) {
    RequestStop(StopReason::kMaxEvaluations,
                "evaluation budget max_evaluations = " + std::to_string(options_.max_evaluations) +
                    " used up");
    return false;
  }
  if (options_.max_time_s > 0.0 && ElapsedSeconds() >= options_.max_time_s) {
    RequestStop(StopReason::kMaxTime,
                "time limit max_time_s = " + std::to_string(options_.max_time_s) + " s reached");
    return false;
  }
  return true;
}

const ProblemEvaluation* ProblemEvaluator::Evaluate(const Eigen::VectorXd& x) {
  if (has_cached_evaluation_ && x.size() == cached_x_.size() && x == cached_x_) {
    return &cached_evaluation_;
  }
  if (!CheckBudgets()) return nullptr;
  ProblemEvaluation evaluation;
  try {
    evaluation = problem_.Evaluate(x);
  } catch (...) {
    RequestStop(StopReason::kCallbackError,
                "problem '" + problem_.name() +
                    "' threw in Evaluate(): " + DescribeException(std::current_exception()));
    return nullptr;
  }
  ++num_evaluations_;
  if (evaluation.constraints.size() != m_) {
    RequestStop(StopReason::kCallbackError,
                "problem '" + problem_.name() + "' returned " +
                    std::to_string(evaluation.constraints.size()) +
                    " constraint values, expected num_constraints() = " + std::to_string(m_));
    return nullptr;
  }
  cached_x_ = x;
  cached_evaluation_ = std::move(evaluation);
  has_cached_evaluation_ = true;
  Record(x, cached_evaluation_);
  MaybeReportProgress();
  return StopRequested() ? nullptr : &cached_evaluation_;
}

void ProblemEvaluator::Record(const Eigen::VectorXd& x, const ProblemEvaluation& evaluation) {
  const double violation = MaxConstraintViolation(evaluation.constraints, x, lower_, upper_);
  const bool finite = std::isfinite(evaluation.objective) && std::isfinite(violation);
  const bool feasible = finite && violation <= options_.constraint_tolerance;
  if (finite) {
    const auto update = [&](BestPoint& best) {
      if (Better(evaluation.objective, violation, feasible, best)) {
        best.x = x;
        best.objective = evaluation.objective;
        best.violation = violation;
        best.feasible = feasible;
      }
    };
    update(start_best_);
    update(overall_best_);
  }
  if (options_.record_history) {
    HistoryEntry entry;
    entry.evaluation = num_evaluations_;
    entry.start_index = start_index_;
    entry.elapsed_s = ElapsedSeconds();
    entry.objective = evaluation.objective;
    entry.constraint_violation = violation;
    entry.best_feasible_objective =
        overall_best_.feasible ? overall_best_.objective : std::numeric_limits<double>::infinity();
    history_.push_back(entry);
  }
}

const GradientEvaluation* ProblemEvaluator::Gradients(const Eigen::VectorXd& x) {
  if (has_cached_gradients_ && x.size() == cached_gradient_x_.size() && x == cached_gradient_x_) {
    return &cached_gradients_;
  }
  if (StopRequested()) return nullptr;
  GradientEvaluation gradients;
  if (problem_.HasGradients()) {
    try {
      gradients.objective_gradient = problem_.ObjectiveGradient(x);
      gradients.constraint_jacobian =
          m_ > 0 ? problem_.ConstraintJacobian(x) : Eigen::MatrixXd(0, n_);
    } catch (...) {
      RequestStop(StopReason::kCallbackError, "problem '" + problem_.name() +
                                                  "' threw in a gradient callback: " +
                                                  DescribeException(std::current_exception()));
      return nullptr;
    }
    if (gradients.objective_gradient.size() != n_ || gradients.constraint_jacobian.rows() != m_ ||
        gradients.constraint_jacobian.cols() != n_) {
      RequestStop(StopReason::kCallbackError, "problem '" + problem_.name() +
                                                  "' returned a gradient or Jacobian of the "
                                                  "wrong shape");
      return nullptr;
    }
  } else {
    // Finite differences of [f; g] together, so that each perturbed point costs
    // one Evaluate().
    const ProblemEvaluation* center = Evaluate(x);
    if (center == nullptr) return nullptr;
    Eigen::VectorXd value(1 + m_);
    value[0] = center->objective;
    value.tail(m_) = center->constraints;
    const auto stacked = [this](const Eigen::VectorXd& at) {
      const ProblemEvaluation* evaluation = Evaluate(at);
      if (evaluation == nullptr) throw EvaluationRefused{};
      Eigen::VectorXd out(1 + m_);
      out[0] = evaluation->objective;
      out.tail(m_) = evaluation->constraints;
      return out;
    };
    try {
      const FiniteDifferenceJacobian fd =
          ComputeFiniteDifferenceJacobian(stacked, x, value, lower_, upper_);
      gradients.objective_gradient = fd.jacobian.row(0).transpose();
      gradients.constraint_jacobian = fd.jacobian.bottomRows(m_);
    } catch (const EvaluationRefused&) {
      return nullptr;
    } catch (...) {
      RequestStop(StopReason::kCallbackError,
                  "finite differences failed: " + DescribeException(std::current_exception()));
      return nullptr;
    }
  }
  ++num_gradient_evaluations_;
  cached_gradient_x_ = x;
  cached_gradients_ = std::move(gradients);
  has_cached_gradients_ = true;
  return &cached_gradients_;
}

void ProblemEvaluator::SetIterations(std::int64_t iterations_in_start) {
  start_iterations_ = iterations_in_start;
  CheckBudgets();
  MaybeReportProgress();
}

void ProblemEvaluator::BeginStart(int start_index) {
  start_index_ = start_index;
  start_first_evaluation_ = num_evaluations_;
  iterations_before_start_ += start_iterations_;
  start_iterations_ = 0;
  start_best_ = BestPoint();
  has_cached_evaluation_ = false;
  has_cached_gradients_ = false;
}

void ProblemEvaluator::MaybeReportProgress() {
  if (!options_.progress_callback) return;
  const double now = ElapsedSeconds();
  if (last_progress_s_ >= 0.0 && now - last_progress_s_ < options_.progress_interval_s) return;
  ReportProgress();
}

void ProblemEvaluator::ReportProgress() {
  if (!options_.progress_callback) return;
  ProgressReport report;
  report.backend = backend_;
  report.start_index = start_index_;
  report.num_starts = options_.num_starts;
  report.evaluations = num_evaluations_;
  report.iterations =
      backend_ == "ipopt" ? iterations_before_start_ + start_iterations_ : num_evaluations_;
  report.elapsed_s = ElapsedSeconds();
  report.best_feasible_objective =
      overall_best_.feasible ? overall_best_.objective : std::numeric_limits<double>::infinity();
  report.best_violation = overall_best_.violation;
  report.evaluations_per_second =
      report.elapsed_s > 0.0 ? static_cast<double>(num_evaluations_) / report.elapsed_s : 0.0;
  double remaining = std::numeric_limits<double>::quiet_NaN();
  if (options_.max_time_s > 0.0) remaining = remaining_time_s();
  if (report.evaluations_per_second > 0.0) {
    const double by_evaluations =
        static_cast<double>(remaining_evaluations()) / report.evaluations_per_second;
    remaining = std::isnan(remaining) ? by_evaluations : std::min(remaining, by_evaluations);
  }
  report.estimated_remaining_s = remaining;
  last_progress_s_ = report.elapsed_s;
  try {
    options_.progress_callback(report);
  } catch (...) {
    RequestStop(StopReason::kCallbackError,
                "progress callback threw: " + DescribeException(std::current_exception()));
  }
}

void ProblemEvaluator::FillSummary(OptimizationSummary* summary) const {
  summary->num_evaluations = num_evaluations_;
  summary->num_objective_requests = num_objective_requests_;
  summary->num_constraint_requests = num_constraint_requests_;
  summary->num_gradient_evaluations = num_gradient_evaluations_;
  summary->num_iterations = iterations_before_start_ + start_iterations_;
  summary->wall_time_s = ElapsedSeconds();
  if (!overall_best_.empty()) {
    summary->x = overall_best_.x;
    summary->objective = overall_best_.objective;
    summary->max_constraint_violation = overall_best_.violation;
    summary->feasible = overall_best_.feasible;
  }
  summary->history = history_;
}

namespace {

bool IsBudgetOrSuccess(TerminationType type) {
  return type == TerminationType::kConverged || type == TerminationType::kMaxEvaluations ||
         type == TerminationType::kMaxTime;
}

TerminationType FromStopReason(StopReason reason) {
  switch (reason) {
    case StopReason::kMaxEvaluations:
      return TerminationType::kMaxEvaluations;
    case StopReason::kMaxTime:
      return TerminationType::kMaxTime;
    case StopReason::kCallbackError:
      return TerminationType::kCallbackError;
    case StopReason::kNone:
      break;
  }
  return TerminationType::kFailure;
}

}  // namespace

OptimizationSummary RunMultiStart(OptimizationProblem& problem, const OptimizerOptions& options,
                                  const std::string& backend, const std::string& algorithm,
                                  bool require_finite_bounds, const StartFunction& run_start) {
  OptimizationSummary summary;
  summary.backend = backend;
  summary.algorithm = algorithm;
  const auto begin = std::chrono::steady_clock::now();
  const auto invalid = [&](const std::string& message) {
    summary.termination = TerminationType::kInvalidProblem;
    summary.message = message;
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return summary;
  };
  std::string error;
  try {
    summary.problem_name = problem.name();
    if (!ValidateProblem(problem, &error)) return invalid(error);
  } catch (...) {
    return invalid("problem threw while describing itself: " +
                   DescribeException(std::current_exception()));
  }
  const Eigen::VectorXd lower = problem.lower_bounds();
  const Eigen::VectorXd upper = problem.upper_bounds();
  const bool finite_bounds = lower.allFinite() && upper.allFinite();
  if (!finite_bounds && (require_finite_bounds || options.num_starts > 1)) {
    return invalid(std::string("problem '") + problem.name() + "' has infinite bounds, but " +
                   (require_finite_bounds
                        ? "algorithm " + algorithm + " needs finite bounds"
                        : "multi-start sampling (num_starts = " +
                              std::to_string(options.num_starts) + ") needs finite bounds"));
  }

  ProblemEvaluator evaluator(problem, options, backend);
  std::mt19937_64 generator(options.seed);
  const int n = problem.num_variables();
  bool cut_short = false;
  int good_starts = 0;  // converged with a feasible best point
  for (int k = 0;; ++k) {
    // After the num_starts starts, replacement starts while fewer than num_starts converged
    // feasible (OptimizerOptions::replacement_starts). They continue the same draws, so start
    // k's seed and point do not depend on how the others ended.
    if (k >= options.num_starts &&
        (good_starts >= options.num_starts || k - options.num_starts >= options.replacement_starts)) {
      break;
    }
    // The draws happen whether or not the start runs, in a fixed order: seed,
    // then point.
    const std::uint64_t seed = generator();
    Eigen::VectorXd start_point = problem.initial_point();
    if (k > 0) {
      for (int j = 0; j < n; ++j) {
        std::uniform_real_distribution<double> uniform(lower[j], upper[j]);
        start_point[j] = uniform(generator);
      }
    }
    // A replacement start needs budget left to be one (a regular start with none is recorded,
    // stopped on the budget, as before replacements existed).
    if (k >= options.num_starts && evaluator.remaining_evaluations() <= 0) {
      evaluator.RequestStop(StopReason::kMaxEvaluations,
                            "evaluation budget max_evaluations = " +
                                std::to_string(options.max_evaluations) + " used up");
    }
    if (evaluator.StopRequested()) {
      cut_short = true;
      break;
    }
    evaluator.BeginStart(k);
    const auto start_begin = std::chrono::steady_clock::now();
    StartOutcome outcome;
    try {
      outcome = run_start(start_point, seed, evaluator);
    } catch (...) {
      // Adapters catch everything at the backend boundary; this is the last
      // line of defence.
      outcome.termination = TerminationType::kFailure;
      outcome.message = "backend adapter threw: " + DescribeException(std::current_exception());
    }
    StartResult result;
    result.start_index = k;
    result.seed = seed;
    result.start_point = start_point;
    result.backend_status = outcome.backend_status;
    result.evaluations = evaluator.start_evaluations();
    result.iterations = evaluator.start_iterations();
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_begin).count();
    const BestPoint& best = evaluator.start_best();
    if (!best.empty()) {
      result.x = best.x;
      result.objective = best.objective;
      result.max_constraint_violation = best.violation;
      result.feasible = best.feasible;
    }
    result.termination = outcome.termination;
    result.message = outcome.message;
    if (evaluator.StopRequested()) {
      result.termination = FromStopReason(evaluator.stop_reason());
      result.message = evaluator.stop_message();
    }
    if (!result.feasible && IsBudgetOrSuccess(result.termination)) {
      result.message =
          "no evaluated point satisfies the constraints within "
          "constraint_tolerance = " +
          std::to_string(options.constraint_tolerance) +
          " (backend: " + ToString(result.termination) +
          (result.message.empty() ? "" : ", " + result.message) + ")";
      result.termination = TerminationType::kInfeasible;
    }
    if (result.feasible && result.termination == TerminationType::kConverged) ++good_starts;
    if (k >= options.num_starts) ++summary.num_replacement_starts;
    summary.starts.push_back(result);
    if (evaluator.stop_reason() == StopReason::kCallbackError) break;
  }
  if (evaluator.StopRequested() && static_cast<int>(summary.starts.size()) < options.num_starts) {
    cut_short = true;
  }

  evaluator.ReportProgress();
  evaluator.FillSummary(&summary);
  // The best start is the one whose best point is the overall best (the first
  // such one).
  for (std::size_t k = 0; k < summary.starts.size(); ++k) {
    const StartResult& start = summary.starts[k];
    if (start.x.size() == summary.x.size() && summary.x.size() > 0 && start.x == summary.x &&
        start.objective == summary.objective) {
      summary.best_start = static_cast<int>(k);
      break;
    }
  }
  if (summary.best_start < 0 && !summary.starts.empty()) summary.best_start = 0;
  // Agreement of the starts: converged count and spread of the feasible starts' optima.
  for (const StartResult& start : summary.starts) {
    if (start.feasible && start.termination == TerminationType::kConverged) {
      ++summary.num_converged_starts;
    }
    if (!start.feasible || start.x.size() != summary.x.size() || !summary.feasible) continue;
    const double distance = summary.x.size() ? (start.x - summary.x).cwiseAbs().maxCoeff() : 0.0;
    const double relative =
        std::abs(start.objective - summary.objective) / std::max(std::abs(summary.objective), 1e-300);
    summary.start_spread =
        std::isnan(summary.start_spread) ? distance : std::max(summary.start_spread, distance);
    summary.start_objective_spread = std::isnan(summary.start_objective_spread)
                                         ? relative
                                         : std::max(summary.start_objective_spread, relative);
  }

  // Overall termination: a callback error anywhere wins; then the best start's
  // own termination, replaced by the budget that cut the run short;
  // infeasibility overrides success and budgets.
  const StartResult* best_start =
      summary.best_start >= 0 ? &summary.starts[summary.best_start] : nullptr;
  if (evaluator.stop_reason() == StopReason::kCallbackError) {
    summary.termination = TerminationType::kCallbackError;
    summary.message = evaluator.stop_message();
    summary.backend_status = summary.starts.back().backend_status;
  } else if (best_start == nullptr) {
    summary.termination = TerminationType::kFailure;
    summary.message = "no start ran";
  } else {
    summary.termination = best_start->termination;
    summary.message = best_start->message;
    summary.backend_status = best_start->backend_status;
    if ((cut_short || evaluator.StopRequested()) && IsBudgetOrSuccess(summary.termination)) {
      summary.termination = FromStopReason(evaluator.stop_reason());
      const int run = static_cast<int>(summary.starts.size());
      summary.message =
          evaluator.stop_message() + "; " + std::to_string(run) +
          (run < options.num_starts
               ? " of " + std::to_string(options.num_starts) + " starts run"
               : " starts run (" + std::to_string(summary.num_replacement_starts) +
                     " in place of failed ones)");
    }
    if (!summary.feasible && IsBudgetOrSuccess(summary.termination)) {
      summary.termination = TerminationType::kInfeasible;
      summary.message = best_start->message;
    }
  }
  return summary;
}

}  // namespace frlq::internal
