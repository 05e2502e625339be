// Ipopt backend (Ipopt 3.11, MUMPS): interior-point method with a
// limited-memory BFGS Hessian. Gradients come from the problem when
// HasGradients(), otherwise from bounds-respecting finite differences
// (finite_difference.h) of objective and constraints together. Constraints g(x)
// <= 0 are passed with lower bound -inf (Ipopt's nlp_lower_bound_inf) and upper
// bound 0; the constraint Jacobian is dense. Exceptions from the problem are
// caught inside the TNLP callbacks, which return false and stop Ipopt through
// its intermediate callback.
#pragma once

#include "tune/optimizer.h"

namespace frlq {

class IpoptOptimizer : public Optimizer {
 public:
  /// Throws ContractError when options or ipopt_options are invalid.
  IpoptOptimizer(const OptimizerOptions& options, const IpoptOptions& ipopt_options);

  OptimizationSummary Minimize(OptimizationProblem& problem) override;
  std::string backend() const override { return "ipopt"; }
  const OptimizerOptions& options() const override { return options_; }
  const IpoptOptions& ipopt_options() const { return ipopt_options_; }

 private:
  OptimizerOptions options_;
  IpoptOptions ipopt_options_;
};

}  // namespace frlq
