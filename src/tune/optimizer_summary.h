// What an Optimizer returns: termination type, best point and its feasibility,
// counts, per-start results and the convergence history.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace frlq {

enum class TerminationType {
  kConverged,         ///< backend's convergence test met and the best point is feasible
  kMaxEvaluations,    ///< OptimizerOptions::max_evaluations or a backend budget
                      ///< (NLopt stage budget, Ipopt max_iter) ran out; best point
                      ///< feasible
  kMaxTime,           ///< OptimizerOptions::max_time_s ran out; best point feasible
  kInfeasible,        ///< no evaluated point had max violation <=
                      ///< constraint_tolerance, or the backend proved local
                      ///< infeasibility
  kCallbackError,     ///< a problem callback (or the progress callback) threw; see
                      ///< message
  kNumericalFailure,  ///< backend failed numerically (round-off, restoration
                      ///< failure, ...)
  kInvalidProblem,    ///< ValidateProblem() failed or the problem does not suit
                      ///< the algorithm
  kFailure,           ///< any other backend failure
};
const char* ToString(TerminationType type);

/// The backend's own status, kept verbatim for diagnosis.
struct BackendStatus {
  int code = 0;         ///< nlopt_result or Ipopt::ApplicationReturnStatus as int
  std::string name;     ///< "NLOPT_XTOL_REACHED", "Solve_Succeeded", ...
  std::string message;  ///< backend's error message when it gives one
};

/// Result of one start of a multi-start run.
struct StartResult {
  int start_index = 0;
  std::uint64_t seed = 0;  ///< seed given to the backend for this start
  Eigen::VectorXd start_point;
  Eigen::VectorXd x;  ///< best point of this start (best feasible, else least
                      ///< violating)
  double objective = std::numeric_limits<double>::quiet_NaN();
  double max_constraint_violation = std::numeric_limits<double>::infinity();
  bool feasible = false;
  TerminationType termination = TerminationType::kFailure;
  BackendStatus backend_status;  ///< status of the backend's last stage for this start
  std::string message;
  std::int64_t evaluations = 0;  ///< problem evaluations spent in this start
  std::int64_t iterations = 0;   ///< backend iterations (Ipopt); 0 for NLopt
  double wall_time_s = 0.0;
};

/// One problem evaluation, in the order made.
struct HistoryEntry {
  std::int64_t evaluation = 0;  ///< 1-based evaluation index over the whole run
  int start_index = 0;
  double elapsed_s = 0.0;             ///< since Minimize() began
  double objective = 0.0;             ///< f at this point
  double constraint_violation = 0.0;  ///< max violation at this point
  double best_feasible_objective = std::numeric_limits<double>::infinity();  ///< so far
};

struct OptimizationSummary {
  std::string backend;    ///< "nlopt" or "ipopt"
  std::string algorithm;  ///< e.g. "ISRES+COBYLA", "ipopt(limited-memory,mumps)"
  std::string problem_name;
  /// Over all starts: kCallbackError when any start hit one (later starts are
  /// not run); otherwise the best start's termination, replaced by
  /// kMaxEvaluations/kMaxTime when that budget cut the run short, and by
  /// kInfeasible when no evaluated point was feasible.
  TerminationType termination = TerminationType::kFailure;
  std::string message;           ///< human-readable reason for termination
  BackendStatus backend_status;  ///< of the best start's last stage (or of the
                                 ///< failing one)

  Eigen::VectorXd x;  ///< best feasible point over all evaluations; when none is
                      ///< feasible, the least violating one
  double objective = std::numeric_limits<double>::quiet_NaN();
  double max_constraint_violation = std::numeric_limits<double>::infinity();
  bool feasible = false;  ///< max_constraint_violation <= constraint_tolerance

  std::int64_t num_evaluations = 0;           ///< problem Evaluate() calls (incl. FD ones)
  std::int64_t num_objective_requests = 0;    ///< objective values the backend asked for
  std::int64_t num_constraint_requests = 0;   ///< constraint vectors the backend asked for
  std::int64_t num_gradient_evaluations = 0;  ///< gradient/Jacobian sets (analytic or FD)
  std::int64_t num_iterations = 0;            ///< backend iterations (Ipopt); 0 for NLopt
  double wall_time_s = 0.0;

  int best_start = -1;  ///< index into starts of the start that found x
  /// Starts whose own termination is kConverged (the backend's x/f tolerance test) with a
  /// feasible best point. A start that stopped on a budget is not counted.
  int num_converged_starts = 0;
  /// Starts run beyond OptimizerOptions::num_starts in place of failed ones
  /// (OptimizerOptions::replacement_starts); starts.size() = num_starts + this (fewer when a
  /// budget or an error cut the run short).
  int num_replacement_starts = 0;
  /// Largest distance between the best point x and the best point of another feasible start,
  /// in the problem's variables (max-norm over coordinates); 0 with one feasible start, NaN
  /// with none. Small when the starts agree on the optimum (evidence it is not a local one).
  double start_spread = std::numeric_limits<double>::quiet_NaN();
  /// Largest relative objective difference |f_start - f| / max(|f|, tiny) over the other
  /// feasible starts (NaN with no feasible start).
  double start_objective_spread = std::numeric_limits<double>::quiet_NaN();
  std::vector<StartResult> starts;
  std::vector<HistoryEntry> history;  ///< empty unless OptimizerOptions::record_history

  /// Feasible and terminated by convergence or a budget
  /// (kConverged/kMaxEvaluations/kMaxTime).
  bool IsUsable() const;
  /// One line: "nlopt ISRES+COBYLA: CONVERGED f=1.23e-05 viol=0 feasible
  /// evals=1234 0.12 s".
  std::string BriefReport() const;
  /// Multi-line report with the backend status, best x, counts and a line per
  /// start.
  std::string FullReport() const;
  /// CSV with header
  /// "evaluation,start,elapsed_s,objective,constraint_violation,
  /// best_feasible_objective" and one row per history entry (full precision,
  /// "inf" for none).
  std::string HistoryCsv() const;
};

}  // namespace frlq
