#include "tune/finite_difference.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/input_error.h"

namespace frlq {

bool FiniteDifferenceOptions::IsValid(std::string* error) const {
  std::ostringstream out;
  if (!(relative_step > 0.0 && relative_step <= 0.1)) {
    out << "FiniteDifferenceOptions.relative_step = " << relative_step << ": must be in (0, 0.1]";
  } else if (!(typical_scale > 0.0) || !std::isfinite(typical_scale)) {
    out << "FiniteDifferenceOptions.typical_scale = " << typical_scale
        << ": must be finite and > 0";
  } else {
    return true;
  }
  if (error != nullptr) *error = out.str();
  return false;
}

FiniteDifferenceJacobian ComputeFiniteDifferenceJacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& function,
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& value_at_x,
    const Eigen::Ref<const Eigen::VectorXd>& lower, const Eigen::Ref<const Eigen::VectorXd>& upper,
    const FiniteDifferenceOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  const Eigen::Index n = x.size();
  Require(lower.size() == n && upper.size() == n,
          "ComputeFiniteDifferenceJacobian: bound sizes differ from x size");
  for (Eigen::Index j = 0; j < n; ++j) {
    Require(x[j] >= lower[j] && x[j] <= upper[j],
            "ComputeFiniteDifferenceJacobian: x[" + std::to_string(j) + "] outside the bounds");
  }
  const Eigen::Index k = value_at_x.size();
  FiniteDifferenceJacobian result;
  result.jacobian.resize(k, n);
  Eigen::VectorXd point = x;
  const auto call = [&](const Eigen::VectorXd& at) {
    Eigen::VectorXd value = function(at);
    ++result.num_evaluations;
    Require(value.size() == k, "ComputeFiniteDifferenceJacobian: function output size changed");
    return value;
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = options.relative_step * std::max(std::abs(x[j]), options.typical_scale);
    const double room_up = upper[j] - x[j];
    const double room_down = x[j] - lower[j];
    if (room_up >= h && room_down >= h) {
      // Central difference: truncation error h²/6 f'''.
      point[j] = x[j] + h;
      const Eigen::VectorXd forward = call(point);
      point[j] = x[j] - h;
      const Eigen::VectorXd backward = call(point);
      result.jacobian.col(j) = (forward - backward) / ((x[j] + h) - (x[j] - h));
    } else {
      // One-sided second-order formula f'(x) ≈ (-3f(x) + 4f(x+s) - f(x+2s)) /
      // 2s on the side with more room, s = ±h shrunk to half that room when
      // needed (truncation error s²/3 f''').
      const double sign = room_up >= room_down ? 1.0 : -1.0;
      const double room = std::max(room_up, room_down);
      Require(room > 0.0, "ComputeFiniteDifferenceJacobian: variable " + std::to_string(j) +
                              " has lower == upper; it cannot be differentiated");
      const double s = sign * std::min(h, 0.5 * room);
      point[j] = x[j] + s;
      const Eigen::VectorXd one = call(point);
      point[j] = x[j] + 2.0 * s;
      const Eigen::VectorXd two = call(point);
      result.jacobian.col(j) = (-3.0 * value_at_x + 4.0 * one - two) / (2.0 * s);
    }
    point[j] = x[j];
  }
  return result;
}

GradientCheckResult CheckGradients(OptimizationProblem& problem,
                                   const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const FiniteDifferenceOptions& options, double error_floor) {
  Require(problem.HasGradients(),
          "CheckGradients: problem '" + problem.name() + "' has no analytic gradients");
  Require(error_floor > 0.0, "CheckGradients: error_floor must be > 0");
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  Require(x.size() == n, "CheckGradients: x has the wrong size");
  const Eigen::VectorXd point = x;
  const auto stacked = [&](const Eigen::VectorXd& at) {
    const ProblemEvaluation evaluation = problem.Evaluate(at);
    Eigen::VectorXd value(1 + m);
    value[0] = evaluation.objective;
    value.tail(m) = evaluation.constraints;
    return value;
  };
  const FiniteDifferenceJacobian fd = ComputeFiniteDifferenceJacobian(
      stacked, point, stacked(point), problem.lower_bounds(), problem.upper_bounds(), options);

  GradientCheckResult result;
  result.analytic_objective_gradient = problem.ObjectiveGradient(point);
  result.finite_difference_objective_gradient = fd.jacobian.row(0).transpose();
  const Eigen::MatrixXd analytic_jacobian =
      m > 0 ? problem.ConstraintJacobian(point) : Eigen::MatrixXd(0, n);
  Require(result.analytic_objective_gradient.size() == n && analytic_jacobian.rows() == m &&
              analytic_jacobian.cols() == n,
          "CheckGradients: analytic gradient or Jacobian has the wrong shape");
  const auto relative = [error_floor](double a, double b) {
    return std::abs(a - b) / std::max({std::abs(a), std::abs(b), error_floor});
  };
  result.objective_relative_error.resize(n);
  result.constraint_relative_error.resize(m, n);
  result.worst_relative_error_per_variable = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double e = relative(result.analytic_objective_gradient[j], fd.jacobian(0, j));
    result.objective_relative_error[j] = e;
    result.worst_relative_error_per_variable[j] = e;
    if (e > result.max_relative_error || result.worst_variable < 0) {
      result.max_relative_error = e;
      result.worst_function = -1;
      result.worst_variable = j;
    }
    for (int i = 0; i < m; ++i) {
      const double ei = relative(analytic_jacobian(i, j), fd.jacobian(1 + i, j));
      result.constraint_relative_error(i, j) = ei;
      result.worst_relative_error_per_variable[j] =
          std::max(result.worst_relative_error_per_variable[j], ei);
      if (ei > result.max_relative_error) {
        result.max_relative_error = ei;
        result.worst_function = i;
        result.worst_variable = j;
      }
    }
  }
  return result;
}

}  // namespace frlq
