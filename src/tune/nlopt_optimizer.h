// NLopt backend: per start, a derivative-free global stage (ISRES, or DIRECT_L
// / CRS2_LM under AUGLAG when there are constraints) followed by a local polish
// (COBYLA, or BOBYQA / SBPLX under AUGLAG) from the global stage's best point.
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
