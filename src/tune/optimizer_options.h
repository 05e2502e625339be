// Optimizer options: backend-independent (OptimizerOptions) and
// backend-specific (NLoptOptions, IpoptOptions), and the progress report passed
// to OptimizerOptions::progress_callback.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>

namespace frlq {

/// Snapshot of a running optimization, delivered to
/// OptimizerOptions::progress_callback.
struct ProgressReport {
  std::string backend;             ///< "nlopt" or "ipopt"
  int start_index = 0;             ///< 0-based index of the current start
  int num_starts = 1;              ///< OptimizerOptions::num_starts
  std::int64_t evaluations = 0;    ///< problem evaluations so far (all starts, incl. FD ones)
  std::int64_t iterations = 0;     ///< backend iterations so far (Ipopt); equals evaluations
                                   ///< for NLopt, whose algorithms have no common iteration
  double elapsed_s = 0.0;          ///< wall time since Minimize() began, seconds
  double best_feasible_objective;  ///< best feasible objective so far; +inf when
                                   ///< none yet
  double best_violation;           ///< smallest max constraint violation seen so far
  double evaluations_per_second = 0.0;
  /// Estimated seconds left: the smaller of (max_time_s - elapsed) and the time
  /// the remaining evaluation budget takes at the current rate. NaN when
  /// neither limit is set.
  double estimated_remaining_s;
};

/// One line such as "ipopt start 2/4  eval 1234 (410/s)  best 1.234e-02  viol 0
/// ~12 s left".
std::string FormatProgressLine(const ProgressReport& report);

struct OptimizerOptions {
  /// Upper limit on problem evaluations (calls of
  /// OptimizationProblem::Evaluate, including the finite-difference ones),
  /// summed over all starts. Range >= 1. Default 20000: a closed-loop
  /// simulation costs ~1 ms, so the default run stays around 20 s.
  std::int64_t max_evaluations = 20000;
  /// Wall-clock limit for the whole Minimize() call, seconds. 0 = no limit;
  /// otherwise > 0. A time limit makes results depend on machine speed (not
  /// reproducible); prefer max_evaluations when reproducibility matters.
  double max_time_s = 0.0;
  /// Stop when a step changes every x_j by less than
  /// x_relative_tolerance·|x_j|. Range >= 0 (0 disables). NLopt xtol_rel.
  /// Default 1e-6. Ipopt ignores it (uses IpoptOptions::tol on the KKT error).
  double x_relative_tolerance = 1e-6;
  /// Stop when a step changes every x_j by less than this absolute amount.
  /// Range >= 0 (0 disables). NLopt xtol_abs. Default 0. Ipopt ignores it.
  double x_absolute_tolerance = 0.0;
  /// Stop when f changes by less than f_relative_tolerance·|f|. Range >= 0 (0
  /// disables). NLopt ftol_rel. Default 1e-10. Ipopt ignores it.
  double f_relative_tolerance = 1e-10;
  /// Stop when f changes by less than this absolute amount. Range >= 0 (0
  /// disables). NLopt ftol_abs. Default 0. Ipopt ignores it.
  double f_absolute_tolerance = 0.0;
  /// Stop a start as converged once a feasible point has f <= this value (a target met: a
  /// criterion such as |t_s - target| that cannot usefully go lower). -infinity disables (the
  /// default). NLopt stopval (the polishing restarts are then skipped); Ipopt ignores it.
  double objective_stop_value = -std::numeric_limits<double>::infinity();
  /// A point is feasible when max_i g_i(x) <= constraint_tolerance (in the
  /// units of g). Range (0, 1). Default 1e-6. Passed to NLopt as the constraint
  /// tolerance and to Ipopt as constr_viol_tol.
  double constraint_tolerance = 1e-6;
  /// Seed of the std::mt19937_64 that draws the multi-start points and the
  /// per-start backend seeds (NLopt's ISRES/CRS2 are stochastic). Same seed,
  /// same options, same problem => identical result (without a time limit). Any
  /// value.
  std::uint64_t seed = 1;
  /// Number of starts. Start 0 begins at the problem's initial point;
  /// starts 1.. at points drawn uniformly within the bounds (the bounds must
  /// then be finite). Range [1, 10000]. Default 1.
  int num_starts = 1;
  /// Extra starts run in place of starts that did not end converged with a feasible best point
  /// (a local minimum of the constraint violation, a numerical failure, a budget), so that the
  /// run aims at num_starts converged feasible starts: after the num_starts starts, one more
  /// start (the next draws of the same generator: start k has the same seed and point whatever
  /// ran before) while fewer than num_starts have converged feasible, at most this many. The
  /// failed starts stay in the summary as they ended. Why: a local algorithm started from a
  /// point in the wrong basin ends at a local minimum of the violation however well it is
  /// tuned (COBYLA and SLSQP on the robust FRLQ tuning problem: 1 start in 4 to 6); one more
  /// start is cheap when the local stage is, and more reliable than a larger global stage.
  /// Range [0, 10000]. Default 0 (exactly num_starts starts).
  int replacement_starts = 0;
  /// Record every evaluation in OptimizationSummary::history (for
  /// HistoryCsv()). Costs ~48 bytes per evaluation. Default true.
  bool record_history = true;
  /// Called at most once per progress_interval_s (and once at the end) from the
  /// optimizing thread. May be empty. Exceptions it throws are treated like
  /// callback errors.
  std::function<void(const ProgressReport&)> progress_callback;
  /// Minimum seconds between progress callbacks. Range >= 0. Default 0.2 (5
  /// lines per second).
  double progress_interval_s = 0.2;

  /// True when every field is in range; otherwise false and *error names the
  /// field, its value and the violated constraint (error may be nullptr).
  bool IsValid(std::string* error) const;
};

/// Options of the NLopt backend (nlopt_optimizer.h).
struct NLoptOptions {
  /// Derivative-free global stage run first in every start: "ISRES" (handles
  /// the inequality constraints itself), "DIRECT_L" or "CRS2_LM" (wrapped in
  /// NLopt's AUGLAG when the problem has constraints), or "none" (local stage
  /// only). Global algorithms need finite bounds. Default "ISRES".
  std::string global_algorithm = "ISRES";
  /// Local stage, started from the global stage's best point (from the start
  /// point when global_algorithm is "none"): derivative-free "COBYLA" (handles
  /// constraints), "BOBYQA" or "SBPLX" (wrapped in AUGLAG when there are
  /// constraints); gradient-based "SLSQP", "MMA" or "CCSAQ" (handle inequality
  /// constraints; the problem's gradients, else finite differences, 2n
  /// evaluations each); or "none". Default "COBYLA". Why SLSQP on a problem
  /// with exact gradients: tens of evaluations a start instead of hundreds, and
  /// a start that ends at a local minimum of the violation ends early (see
  /// nlopt_optimizer.h and OptimizerOptions::replacement_starts).
  std::string local_algorithm = "COBYLA";
  /// Evaluation budget of the global stage per start. Range >= 1. Default 4000:
  /// ISRES needs a few hundred generations of its default population 20(n+1) to
  /// locate the basin for n <= 20.
  int global_max_evaluations = 4000;
  /// Evaluation budget of the local stage per start. Range >= 1. Default 2000.
  int local_max_evaluations = 2000;
  /// Population of ISRES/CRS2_LM. 0 = NLopt's default (ISRES 20(n+1), CRS2
  /// 10(n+1)); otherwise
  /// >= n+1 (CRS2 needs a simplex). Default 0.
  int population = 0;
  /// Initial step of the local algorithm as a fraction of each variable's bound
  /// range (of max(1, |x_j|) where a bound is infinite). Range (0, 1].
  /// Default 0.05: the local stage polishes a point the global stage already
  /// placed in the right basin.
  double local_initial_step_fraction = 0.05;
  /// Evaluation budget of each AUGLAG subproblem as a fraction of its stage
  /// budget. Range (0, 1]. Default 0.2: AUGLAG needs several penalty updates,
  /// each a full subproblem solve.
  double auglag_subproblem_fraction = 0.2;
  /// Restarts of the local stage from its best point after it converged (a fresh model with
  /// the full initial step each time), until one improves the best objective (the violation
  /// while infeasible) by less than polish_tolerance relative. A start whose restarts are used
  /// up while still improving is reported as not converged (kMaxEvaluations). Range [0, 100];
  /// 0 = accept the local stage's own test. Default 6: COBYLA's linear models stop early on a
  /// curved active constraint; on the canonical FRLQ problem 2-4 restarts reach the optimum.
  int polish_restarts = 6;
  /// Improvement of the objective, relative to max(|f|, 1), below which a polishing restart
  /// confirms the point.
  /// Range (0, 1). Default 1e-5 (a hundredth of the 0.1 % the tuned designs are compared at).
  double polish_tolerance = 1e-5;

  /// NLopt sees each run of this many consecutive constraints as one, their maximum (the last
  /// run may be shorter): the feasible set is the same, and COBYLA, whose every iteration costs
  /// O(m n^2) in the number m of constraints it is given, runs m/size times cheaper. Range
  /// [1, 100000]; 1 = every constraint on its own (the default). For problems whose
  /// consecutive constraints are samples of one smooth signal (the tuning problem's sampled
  /// formulation: a step response at every millisecond, ~6500 rows per model), the max over
  /// a few tens of samples stays a continuous, piecewise smooth function of x. But its kinks
  /// cost COBYLA reliability: on the canonical first-order tuning config (three 13-state truth
  /// models; issue 10 item 7, 2026-12-17),
  /// sizes 5-100 cut the time per evaluation to ~0.5 ms from ~1 ms, yet in 5 of 7 runs one start
  /// ended infeasible on its budget or on a round-off failure (size 1: 0 of 6). Keep 1 unless
  /// measured on the problem at hand.
  int constraint_block_size = 1;

  /// True when every field is valid; otherwise false with *error naming field,
  /// value and constraint (error may be nullptr).
  bool IsValid(std::string* error) const;
};

/// Options of the Ipopt backend (ipopt_optimizer.h). The Hessian is always
/// approximated by limited-memory BFGS (hessian_approximation =
/// limited-memory): the problems here give at most first derivatives. Ipopt's
/// banner and output are always suppressed (print_level 0, sb yes).
struct IpoptOptions {
  /// Ipopt "tol": desired convergence tolerance on the scaled NLP error (KKT
  /// residual). Range (0, 1). Default 1e-8 (Ipopt's default).
  double tol = 1e-8;
  /// Ipopt "acceptable_tol": looser tolerance that terminates with
  /// Solved_To_Acceptable_Level after acceptable_iter acceptable iterations.
  /// Range [tol, 1). Default 1e-6; finite-difference gradients rarely allow the
  /// KKT error much below ~1e-7.
  double acceptable_tol = 1e-6;
  /// Ipopt "acceptable_iter". Range >= 0. Default 15 (Ipopt's default).
  int acceptable_iter = 15;
  /// Ipopt "max_iter" per start. Range >= 0. Default 3000 (Ipopt's default).
  int max_iter = 3000;
  /// Ipopt "mu_strategy": "monotone" or "adaptive". Default "adaptive": with
  /// quasi-Newton Hessians it usually needs fewer iterations than
  /// Fiacco-McCormick.
  std::string mu_strategy = "adaptive";
  /// Ipopt "derivative_test": "none" or "first-order" (checks the problem's
  /// analytic gradients; the output is suppressed with print_level 0, so use
  /// finite_difference.h's CheckGradients() for a result you can read). Default
  /// "none".
  std::string derivative_test = "none";
  /// Ipopt "linear_solver". Debian's coinor-libipopt ships only "mumps".
  /// Default "mumps".
  std::string linear_solver = "mumps";
  /// Ipopt "limited_memory_max_history". Range >= 0. Default 6 (Ipopt's
  /// default).
  int limited_memory_max_history = 6;
  /// Ipopt "bound_relax_factor". Range >= 0. Default 0 (Ipopt uses 1e-8): the
  /// problem is then never evaluated outside its bounds, where the tuning
  /// layer's simulation may be undefined.
  double bound_relax_factor = 0.0;
  /// Ipopt "print_level", 0..12. Default 0 (silent); larger values print to
  /// stdout.
  int print_level = 0;

  /// True when every field is valid; otherwise false with *error naming field,
  /// value and constraint (error may be nullptr).
  bool IsValid(std::string* error) const;
};

}  // namespace frlq
