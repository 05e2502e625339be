// Finite-difference Jacobians that respect bounds, and a gradient checker.
//
// Step for variable j: h_j = relative_step · max(|x_j|, typical_scale). Central
// differences (f(x+h e_j) - f(x-h e_j)) / 2h where both points lie within
// [lower, upper]; otherwise the second-order one-sided formula (-3 f(x) + 4
// f(x±h e_j) - f(x±2h e_j)) / (±2h) on the side that fits, with h shrunk to fit
// when the bound range is smaller than 2h. All evaluation points lie within the
// bounds. Both formulas have O(h²) truncation error.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>

#include "tune/optimizer_problem.h"

namespace frlq {

struct FiniteDifferenceOptions {
  /// Relative step. Range (0, 0.1]. Default eps^(1/3) ≈ 6.06e-6, which balances
  /// the O(h²) truncation error against the O(eps/h) round-off error of a
  /// second-order formula (total ~eps^(2/3) ≈ 4e-11 relative). sqrt(eps)
  /// ≈ 1.5e-8, the optimum of a first-order formula, would give only ~1e-8
  /// here.
  double relative_step = 6.0554544523933395e-06;
  /// Scale below which |x_j| does not shrink the step (so x_j = 0 gets a usable
  /// step). Range > 0. Default 1: the tuning layer's variables are logarithms
  /// of O(1).
  double typical_scale = 1.0;

  bool IsValid(std::string* error) const;
};

struct FiniteDifferenceJacobian {
  Eigen::MatrixXd jacobian;  ///< rows = outputs of the function, columns = variables
  int num_evaluations = 0;   ///< function calls made (not counting the given value at x)
};

/// Jacobian of `function` (R^n -> R^k) at x within [lower, upper]. value_at_x =
/// function(x), supplied by the caller who already has it. Exceptions from
/// `function` propagate. Throws ContractError on mismatched sizes or x outside
/// the bounds.
FiniteDifferenceJacobian ComputeFiniteDifferenceJacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& function,
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& value_at_x,
    const Eigen::Ref<const Eigen::VectorXd>& lower, const Eigen::Ref<const Eigen::VectorXd>& upper,
    const FiniteDifferenceOptions& options = {});

struct GradientCheckResult {
  /// |analytic - fd| / max(|analytic|, |fd|, error_floor) per variable for
  /// df/dx, size n.
  Eigen::VectorXd objective_relative_error;
  /// Same per entry of dg/dx, m×n.
  Eigen::MatrixXd constraint_relative_error;
  /// Worst relative error per variable over the objective and all constraints,
  /// size n.
  Eigen::VectorXd worst_relative_error_per_variable;
  double max_relative_error = 0.0;
  int worst_function = -1;  ///< -1 = objective, i >= 0 = constraint i
  int worst_variable = -1;
  Eigen::VectorXd analytic_objective_gradient;
  Eigen::VectorXd finite_difference_objective_gradient;
};

/// Compares problem.ObjectiveGradient()/ConstraintJacobian() with finite
/// differences at x. error_floor (> 0) keeps near-zero derivatives from giving
/// huge relative errors; default 1e-6. Requires problem.HasGradients()
/// (ContractError otherwise); exceptions from callbacks propagate.
GradientCheckResult CheckGradients(OptimizationProblem& problem,
                                   const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const FiniteDifferenceOptions& options = {},
                                   double error_floor = 1e-6);

}  // namespace frlq
