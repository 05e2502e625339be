// The problem an Optimizer solves:
//
//   minimize f(x)  subject to  lower <= x <= upper,  g_i(x) <= 0  (i = 0..m-1),
//   x in R^n.
//
// A problem derives from OptimizationProblem and implements at least
// num_variables(), the bounds, initial_point() and Objective(); constrained
// problems also implement num_constraints() and Constraints(). A problem whose
// objective and constraints come out of one expensive computation (one
// closed-loop simulation) overrides Evaluate() to return both at once; the
// optimizers only ever call Evaluate() and cache its result by x, so
// Objective()/Constraints() are then never called by them (implement them as
// Evaluate(x).objective / .constraints).
//
// Analytic derivatives are optional (HasGradients()); without them the Ipopt
// adapter uses finite differences (finite_difference.h) and the NLopt adapter
// uses derivative-free algorithms.
//
// Callbacks may throw any exception; the adapters catch it at the backend
// boundary, stop the backend and report TerminationType::kCallbackError with
// the exception's message. Callbacks should return finite numbers; a non-finite
// objective or constraint value is never accepted as a best point (it is passed
// on to the backend: NLopt sees HUGE_VAL, Ipopt sees an evaluation error and
// cuts its step back).
#pragma once

#include <Eigen/Dense>
#include <string>

namespace frlq {

/// Objective and constraint values at one point, as returned by
/// OptimizationProblem::Evaluate().
struct ProblemEvaluation {
  double objective = 0.0;
  Eigen::VectorXd constraints;  ///< g(x), size num_constraints(); feasible when all <= 0
};

class OptimizationProblem {
 public:
  virtual ~OptimizationProblem() = default;

  /// n >= 1.
  virtual int num_variables() const = 0;
  /// m >= 0 inequality constraints g(x) <= 0. Default 0.
  virtual int num_constraints() const { return 0; }
  /// Size n; entries may be -infinity (but NLopt global algorithms and
  /// multi-start sampling need finite bounds: the optimizer reports
  /// kInvalidProblem otherwise).
  virtual Eigen::VectorXd lower_bounds() const = 0;
  /// Size n; upper >= lower; entries may be +infinity (see lower_bounds()).
  virtual Eigen::VectorXd upper_bounds() const = 0;
  /// Size n, within the bounds. Start 0 of a multi-start run begins here.
  virtual Eigen::VectorXd initial_point() const = 0;
  /// Name used in reports ("rosenbrock", "frlq_axis1").
  virtual std::string name() const { return "problem"; }

  /// f(x). x has size n and lies within the bounds.
  virtual double Objective(const Eigen::VectorXd& x) = 0;
  /// g(x), size m. Default: empty vector (only valid when num_constraints() ==
  /// 0).
  virtual Eigen::VectorXd Constraints(const Eigen::VectorXd& x);
  /// Combined hook: objective and constraints at x together. Default calls
  /// Objective() then Constraints(). Override when one computation yields both.
  virtual ProblemEvaluation Evaluate(const Eigen::VectorXd& x);

  /// True when ObjectiveGradient() and ConstraintJacobian() are implemented.
  /// Default false.
  virtual bool HasGradients() const { return false; }
  /// df/dx, size n. Default throws ContractError (called only when
  /// HasGradients()).
  virtual Eigen::VectorXd ObjectiveGradient(const Eigen::VectorXd& x);
  /// dg/dx, dense m×n (row i = gradient of g_i). Default throws ContractError.
  virtual Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd& x);
};

/// Checks the problem's sizes and bounds: n >= 1, m >= 0, bound vectors of size
/// n with lower <= upper and no NaN, initial point of size n, finite and within
/// the bounds. Returns true when valid; otherwise false with a message naming
/// the quantity, index and value.
bool ValidateProblem(OptimizationProblem& problem, std::string* error);

/// Largest violation max(0, max_i g_i, max_j (lower_j - x_j), max_j (x_j -
/// upper_j)). Non-finite constraint values count as +infinity.
double MaxConstraintViolation(const Eigen::Ref<const Eigen::VectorXd>& constraints,
                              const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& lower,
                              const Eigen::Ref<const Eigen::VectorXd>& upper);

}  // namespace frlq
