#include "tune/optimizer_problem.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/input_error.h"

namespace frlq {

Eigen::VectorXd OptimizationProblem::Constraints(const Eigen::VectorXd& /*x*/) {
  Require(num_constraints() == 0,
          "OptimizationProblem::Constraints must be "
          "overridden when num_constraints() > 0");
  return Eigen::VectorXd();
}

ProblemEvaluation OptimizationProblem::Evaluate(const Eigen::VectorXd& x) {
  ProblemEvaluation evaluation;
  evaluation.objective = Objective(x);
  evaluation.constraints = Constraints(x);
  return evaluation;
}

Eigen::VectorXd OptimizationProblem::ObjectiveGradient(const Eigen::VectorXd& /*x*/) {
  throw ContractError("OptimizationProblem::ObjectiveGradient called on problem '" + name() +
                      "' that has no analytic gradients");
}

Eigen::MatrixXd OptimizationProblem::ConstraintJacobian(const Eigen::VectorXd& /*x*/) {
  throw ContractError("OptimizationProblem::ConstraintJacobian called on problem '" + name() +
                      "' that has no analytic gradients");
}

bool ValidateProblem(OptimizationProblem& problem, std::string* error) {
  std::ostringstream message;
  const auto fail = [&]() {
    if (error != nullptr) *error = "problem '" + problem.name() + "': " + message.str();
    return false;
  };
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  if (n < 1) {
    message << "num_variables() = " << n << ", expected >= 1";
    return fail();
  }
  if (m < 0) {
    message << "num_constraints() = " << m << ", expected >= 0";
    return fail();
  }
  const Eigen::VectorXd lower = problem.lower_bounds();
  const Eigen::VectorXd upper = problem.upper_bounds();
  const Eigen::VectorXd x0 = problem.initial_point();
  if (lower.size() != n || upper.size() != n || x0.size() != n) {
    message << "sizes of lower_bounds() = " << lower.size() << ", upper_bounds() = " << upper.size()
            << ", initial_point() = " << x0.size() << ", expected all = num_variables() = " << n;
    return fail();
  }
  for (int j = 0; j < n; ++j) {
    if (std::isnan(lower[j]) || std::isnan(upper[j]) || lower[j] > upper[j]) {
      message << "bounds of variable " << j << " are [" << lower[j] << ", " << upper[j]
              << "], expected lower <= upper and no NaN";
      return fail();
    }
    if (!std::isfinite(x0[j]) || x0[j] < lower[j] || x0[j] > upper[j]) {
      message << "initial_point()[" << j << "] = " << x0[j] << ", expected finite and within ["
              << lower[j] << ", " << upper[j] << "]";
      return fail();
    }
  }
  return true;
}

double MaxConstraintViolation(const Eigen::Ref<const Eigen::VectorXd>& constraints,
                              const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& lower,
                              const Eigen::Ref<const Eigen::VectorXd>& upper) {
  double violation = 0.0;
  for (Eigen::Index i = 0; i < constraints.size(); ++i) {
    if (std::isnan(constraints[i])) return std::numeric_limits<double>::infinity();
    violation = std::max(violation, constraints[i]);
  }
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    violation = std::max({violation, lower[j] - x[j], x[j] - upper[j]});
  }
  return violation;
}

}  // namespace frlq
