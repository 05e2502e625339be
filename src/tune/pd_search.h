// The PD baseline's gains by a settling-time target: among the gains (Kp, Kd) within bounds whose
// step settles with overshoot <= max_overshoot_fraction, the ones whose settling time (absolute
// band, StepMetrics::settling_time_absolute_s) is closest to target_settling_s.
//
//   PdSearchOptions options;                     // bounds, target, overshoot, method
//   PdSearchResult r = SearchPdGains(evaluator, options);
//   if (r.found) { ... r.kp_per_m, r.kd_per_m_s, r.termination ... }
//
// Two methods on the same criterion:
// - kOptimizer (default): the problem minimize |t_s - target| subject to overshoot <= max, over
//   log-scaled gains, solved by the NLopt adapter (tune/optimizer.h) with COBYLA from a few
//   starts; a start ends when the criterion reaches settling_tolerance_s (the target is met) or
//   on COBYLA's x/f tolerance tests (the closest reachable point), and the evaluation budget is
//   a guard reported as kMaxEvaluations. Costs some tens to a few hundred evaluations.
// - kGrid: every point of two log-spaced grids (kp_count x kd_count evaluations); the best grid
//   point (ties: the first in kp-major order).
// The criterion has a curve of exact optima (many gain pairs settle at the target): which one
// the optimizer returns depends on the starts (seeded: reproducible), and the distance between
// the starts' optima says how far apart they are.
//
// The evaluator should be a fast one (no margins, series or poles): only the step metrics are
// used. Throws ContractError when the options are invalid (IsValid first for a message).
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "control/design_evaluator.h"
#include "tune/optimizer_summary.h"

namespace frlq {

enum class PdSearchMethod { kOptimizer, kGrid };
const char* ToString(PdSearchMethod method);  ///< "optimizer" / "grid"

struct PdSearchOptions {
  PdSearchMethod method = PdSearchMethod::kOptimizer;
  /// Gain bounds (the grid's ends), V/m and V s/m: 0 < min < max, finite.
  double kp_min = 5.0, kp_max = 2000.0;
  double kd_min = 0.05, kd_max = 100.0;
  /// Settling time aimed at, s (> 0).
  double target_settling_s = 0.4;
  /// Overshoot allowed (fraction, >= 0): a point with more is not a candidate (kOptimizer:
  /// more than this + 1e-11, its constraint tolerance).
  double max_overshoot_fraction = 0.001;
  /// kGrid: points per grid (>= 2, log-spaced from min to max). Default 60.
  int kp_count = 60, kd_count = 60;
  /// kOptimizer: a start has met the target when |t_s - target| <= this, s. (0, target).
  /// Default 1e-5 s: a hundredth of a 1 kHz sample period, below what the interpolated settling
  /// time resolves in practice and far below any grid's spacing.
  double settling_tolerance_s = 1e-5;
  /// kOptimizer: COBYLA starts (the first at the geometric centre of the bounds, the others
  /// uniform in the log-scaled box, seeded). [1, 100]. Default 4.
  int num_starts = 4;
  std::uint64_t seed = 1;
  /// kOptimizer: evaluation guard over all starts (a stop on it is reported, not converged).
  /// >= 1. Default 2000 (a converged search uses a few hundred).
  int max_evaluations = 2000;

  bool IsValid(std::string* error) const;
};

struct PdSearchResult {
  PdSearchMethod method = PdSearchMethod::kOptimizer;
  /// A candidate (settled, overshoot <= max) was found; kp/kd are then its gains.
  bool found = false;
  double kp_per_m = std::numeric_limits<double>::quiet_NaN();
  double kd_per_m_s = std::numeric_limits<double>::quiet_NaN();
  double settling_time_s = std::numeric_limits<double>::quiet_NaN();
  /// The criterion |t_s - target| at the gains, s (NaN when none found).
  double distance_s = std::numeric_limits<double>::quiet_NaN();
  double overshoot_fraction = std::numeric_limits<double>::quiet_NaN();
  /// kOptimizer: the optimizer's termination over the starts (kConverged: every start that
  /// counted ended on the target or a tolerance test; kMaxEvaluations: the guard stopped it).
  /// kGrid: kConverged once the grid is exhausted (a grid has no other ending).
  TerminationType termination = TerminationType::kFailure;
  std::string message;  ///< how it ended, in words
  std::int64_t evaluations = 0;
  int num_starts = 0;            ///< kOptimizer: starts run
  int num_converged_starts = 0;  ///< kOptimizer: starts ending on the target or a tolerance
  /// kOptimizer: largest distance between the best start's optimum and another feasible
  /// start's, in log10 of the gains (max over Kp, Kd); NaN for the grid.
  double start_spread_log10 = std::numeric_limits<double>::quiet_NaN();
  /// One line: "optimizer (COBYLA x4): converged, Kp 262.4 V/m, Kd 18.74 V s/m, settling 0.4 s
  /// (|t_s - target| 2e-06 s), 212 evaluations".
  std::string BriefReport() const;
};

/// Runs the search on `evaluator` (EvaluatePd). Never throws for numerical failures (no
/// candidate found is found = false with a message).
PdSearchResult SearchPdGains(const DesignEvaluator& evaluator, const PdSearchOptions& options);

}  // namespace frlq
