// Optimizer interface: one Minimize() over an OptimizationProblem, one adapter
// per backend (NLoptOptimizer in nlopt_optimizer.h, IpoptOptimizer in
// ipopt_optimizer.h).
//
//   OptimizerOptions options;
//   options.num_starts = 4;
//   std::unique_ptr<Optimizer> optimizer = MakeOptimizer("ipopt", options);
//   OptimizationSummary summary = optimizer->Minimize(problem);
//   if (!summary.IsUsable()) { ...summary.FullReport()... }
//
// Minimize() does not throw for failures of the problem or the backend: invalid
// problems, exceptions from callbacks, infeasibility and numerical failures are
// reported in the summary's termination type and message. Invalid options are
// rejected when the optimizer is constructed (ContractError; call IsValid() on
// user-supplied options first to get a message for the user).
#pragma once

#include <memory>
#include <string>

#include "tune/optimizer_options.h"
#include "tune/optimizer_problem.h"
#include "tune/optimizer_summary.h"

namespace frlq {

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  /// Runs options().num_starts starts and returns the best result with the
  /// per-start results.
  virtual OptimizationSummary Minimize(OptimizationProblem& problem) = 0;
  /// "nlopt" or "ipopt".
  virtual std::string backend() const = 0;
  virtual const OptimizerOptions& options() const = 0;
};

/// backend: "nlopt" or "ipopt". Throws InputError (location
/// "optimizer.backend") for any other name and ContractError when an options
/// struct is invalid.
std::unique_ptr<Optimizer> MakeOptimizer(const std::string& backend,
                                         const OptimizerOptions& options,
                                         const NLoptOptions& nlopt_options = {},
                                         const IpoptOptions& ipopt_options = {});

}  // namespace frlq
