// NLopt backend: per start, a derivative-free global stage (ISRES, or DIRECT_L
// / CRS2_LM under AUGLAG when there are constraints) followed by a local stage
// from the global stage's best point (from the start point without a global
// stage): derivative-free COBYLA (or BOBYQA / SBPLX under AUGLAG), or
// gradient-based SLSQP, MMA or CCSAQ, which take the inequality constraints
// themselves and the problem's gradients (finite differences of Evaluate()
// when it has none, 2n evaluations a gradient).
//
// Choosing the local algorithm: COBYLA needs no derivatives (a check on a
// problem's gradient code), but builds its linear models from n + 1 points and
// on a tuning problem costs hundreds of evaluations a start, thousands when it
// ends at a local minimum of the constraint violation (it then often runs to its
// budget). SLSQP with exact gradients takes tens of iterations to the same
// optimum, and a start that ends infeasible ends early; with
// OptimizerOptions::replacement_starts another start then replaces it at little
// cost. Measured on the robust FRLQ tuning config (nine truth models, 2026-12-18,
// optimizer seeds 1-20, one core): COBYLA after 300 ISRES evaluations, 10 of 40
// starts at the violation's local minimum (0.092), seed 9 both (no feasible
// point), 0.68-3.0 s; SLSQP from random starts without a global stage, 10 of 50
// starts infeasible and replaced, every run 2 converged starts, 0.18-1.0 s.
// Each start seeds NLopt's random generator (nlopt_srand) with its own seed, so
// runs are reproducible. Uses NLopt's C API; exceptions from the problem are
// caught in the C callbacks, which force NLopt to stop.
//
// Thread safety: NLopt's random generator is process-global, so two NLopt
// optimizations running at once in one process are not reproducible (ISRES,
// CRS2). Run them serially or in separate processes (MPI ranks).
#pragma once

#include "tune/optimizer.h"

namespace frlq {

class NLoptOptimizer : public Optimizer {
 public:
  /// Throws ContractError when options or nlopt_options are invalid.
  NLoptOptimizer(const OptimizerOptions& options, const NLoptOptions& nlopt_options);

  OptimizationSummary Minimize(OptimizationProblem& problem) override;
  std::string backend() const override { return "nlopt"; }
  const OptimizerOptions& options() const override { return options_; }
  const NLoptOptions& nlopt_options() const { return nlopt_options_; }

 private:
  OptimizerOptions options_;
  NLoptOptions nlopt_options_;
};

}  // namespace frlq
