// Evidence of global optimality for a small design space (issue 10 item 5): a space-filling
// sample of the problem's box, every point evaluated with the same objective and constraints the
// optimizer saw and judged feasible by the same constraint tolerance, the best feasible sample
// compared with the optimizer's point; and a landscape, the objective and the constraint
// violation on a grid over two coordinates with the others held at the optimum.
//
// Generic over OptimizationProblem (the tuning layer passes its design part in the optimizer's
// [0, 1] coordinates, so a log-scaled variable is sampled uniformly in its logarithm;
// tune/tuning_verification.h). A sample only ever adds evidence: a feasible sample better than
// the optimizer's point by more than the tolerance is a finding (verdict kSampleBetter), never
// folded into the optimizer's result.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "tune/optimizer_problem.h"

namespace frlq {

struct GlobalVerificationOptions {
  /// Points of the Latin-hypercube sample (latin_hypercube.h). Range [1, 100000]. Default 256:
  /// 16 strata per axis in 2-d, ~6 in 3-d; about 0.2 s on the canonical three-model FRLQ tune.
  int samples = 256;
  /// Seed of the sample. Same seed -> the same points and so the same result. Default 1.
  std::uint64_t seed = 1;
  /// Relative objective tolerance of the verdict: a feasible sample counts as better only when
  /// f_sample < f_optimizer - objective_tolerance * max(|f_optimizer|, 1e-300). Range [0, 1).
  /// Default 1e-3 (0.1 %): finer than any design difference that matters, coarser than the
  /// optimizers' convergence tests (x/f tolerances ~1e-6), so round-off never decides it.
  double objective_tolerance = 1e-3;
  /// A point is feasible when MaxConstraintViolation <= this (the optimizer's own
  /// OptimizerOptions::constraint_tolerance; callers pass that). Range [0, inf). Default 1e-6.
  double constraint_tolerance = 1e-6;

  bool IsValid(std::string* error) const;
};

/// One evaluated point.
struct VerifiedPoint {
  Eigen::VectorXd x;  ///< problem coordinates
  double objective = std::numeric_limits<double>::quiet_NaN();
  double violation = std::numeric_limits<double>::infinity();  ///< MaxConstraintViolation
  bool feasible = false;  ///< violation <= constraint_tolerance and objective finite
};

enum class VerificationVerdict {
  kOptimizerBest,    ///< the optimizer's point is feasible and no feasible sample beats it by
                     ///< more than objective_tolerance
  kSampleBetter,     ///< a feasible sample beats the optimizer's point by more than the
                     ///< tolerance, or is feasible where the optimizer's point is not
  kNoFeasiblePoint,  ///< neither the optimizer's point nor any sample is feasible
};
const char* ToString(VerificationVerdict verdict);

struct GlobalVerificationSummary {
  int samples = 0;
  std::uint64_t seed = 0;
  int dimension = 0;
  double objective_tolerance = 0.0;
  double constraint_tolerance = 0.0;
  int feasible_samples = 0;
  int non_finite_samples = 0;  ///< samples whose objective or constraints were not finite
  VerifiedPoint optimizer;     ///< the optimizer's point, re-evaluated here
  /// Best feasible sample (smallest objective); x empty when no sample is feasible.
  VerifiedPoint best_sample;
  /// (f_optimizer - f_best_sample) / max(|f_optimizer|, 1e-300): positive when the sample is
  /// better. NaN when either is missing or infeasible.
  double relative_gap = std::numeric_limits<double>::quiet_NaN();
  VerificationVerdict verdict = VerificationVerdict::kNoFeasiblePoint;
  double wall_time_s = 0.0;

  /// "256 samples (seed 1), 41 feasible (violation <= 1e-06): best sample f=1.52 vs optimizer
  /// f=1.479, gap -2.8 % -> optimizer_best (tolerance 0.1 %)".
  std::string BriefReport() const;
};

/// The verdict and the relative gap of a set of candidate points against the optimizer's point.
struct VerdictAndGap {
  VerificationVerdict verdict = VerificationVerdict::kNoFeasiblePoint;
  double relative_gap = std::numeric_limits<double>::quiet_NaN();  ///< as in the summary
};

/// The one verdict rule (VerifyGlobalOptimum's, the landscape's): `best_feasible_objective` is the
/// smallest objective of the feasible candidates, NaN when none is feasible. Feasible optimizer:
/// kSampleBetter when the gap exceeds objective_tolerance, else kOptimizerBest (also with no
/// feasible candidate); infeasible optimizer: kSampleBetter with any feasible candidate, else
/// kNoFeasiblePoint.
VerdictAndGap JudgeAgainstOptimizer(const VerifiedPoint& optimizer, double best_feasible_objective,
                                    double objective_tolerance);

/// Samples problem's box [lower_bounds, upper_bounds] (finite: ContractError otherwise) with
/// options.samples Latin-hypercube points, evaluates each through problem.Evaluate(), and
/// compares the best feasible one with `optimum` (size num_variables(), evaluated once more here
/// so that both sides are judged by the same function). Throws ContractError for invalid
/// options or sizes; exceptions of the problem propagate.
GlobalVerificationSummary VerifyGlobalOptimum(OptimizationProblem& problem,
                                              const Eigen::Ref<const Eigen::VectorXd>& optimum,
                                              const GlobalVerificationOptions& options);

/// Objective and feasibility over a points x points grid of two coordinates (evenly spaced from
/// the lower to the upper bound, both included), every other coordinate at `center`.
struct Landscape {
  int variable_a = 0;  ///< coordinate index of the first axis
  int variable_b = 1;
  std::vector<double> a_values;  ///< grid of coordinate a (problem coordinates), size points
  std::vector<double> b_values;
  Eigen::MatrixXd objective;  ///< points x points, (i, j) at (a_values[i], b_values[j])
  Eigen::MatrixXd violation;  ///< MaxConstraintViolation at the same points (+inf: not finite)
  double constraint_tolerance = 0.0;
  Eigen::VectorXd center;  ///< the point the other coordinates are held at (the optimum)
  bool Feasible(int i, int j) const;
  int FeasibleCount() const;
  /// Smallest objective over the feasible grid points; NaN when none is feasible.
  double BestFeasibleObjective() const;
};

/// Throws ContractError for a == b, indices outside [0, n), points < 2, infinite bounds or a
/// center of the wrong size; exceptions of the problem propagate.
Landscape ComputeLandscape(OptimizationProblem& problem,
                           const Eigen::Ref<const Eigen::VectorXd>& center, int variable_a,
                           int variable_b, int points, double constraint_tolerance);

}  // namespace frlq
