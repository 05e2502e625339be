// Small optimization problems with known solutions, shared by the optimizer
// tests (tests/tune/*optimizer_test.cc, finite_difference_test.cc). Each states
// its optimum and where that value comes from.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "tune/optimizer_problem.h"

namespace frlq::testing {

/// Rosenbrock f = 100 (x2 - x1²)² + (1 - x1)² on [-2, 2]², start (-1.2, 1) (the
/// classical one). Analytic: unique minimum f* = 0 at x* = (1, 1). Optional
/// analytic gradient.
class RosenbrockProblem : public OptimizationProblem {
 public:
  explicit RosenbrockProblem(bool with_gradients = true) : with_gradients_(with_gradients) {}
  int num_variables() const override { return 2; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector2d(-2.0, -2.0); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector2d(2.0, 2.0); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(-1.2, 1.0); }
  std::string name() const override { return "rosenbrock"; }
  double Objective(const Eigen::VectorXd& x) override {
    return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
  }
  bool HasGradients() const override { return with_gradients_; }
  Eigen::VectorXd ObjectiveGradient(const Eigen::VectorXd& x) override {
    return Eigen::Vector2d(-400.0 * x[0] * (x[1] - x[0] * x[0]) - 2.0 * (1.0 - x[0]),
                           200.0 * (x[1] - x[0] * x[0]));
  }
  Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd&) override {
    return Eigen::MatrixXd(0, 2);
  }

 private:
  bool with_gradients_;
};

/// Hock & Schittkowski problem 35 (Hock, Schittkowski, "Test Examples for
/// Nonlinear Programming Codes", Springer 1981, p. 57): f = 9 - 8x1 - 6x2 - 4x3
/// + 2x1² + 2x2² + x3² + 2x1x2 + 2x1x3, g = x1 + x2 + 2x3 - 3 <= 0, x >= 0
/// (upper bound 10 added here; inactive), start (0.5, 0.5, 0.5). Convex QP,
/// active constraint: x* = (4/3, 7/9, 4/9), f* = 1/9 (check by hand: the KKT
/// conditions ∇f = -λ∇g with λ = 2/9 hold at x*).
class Hs35Problem : public OptimizationProblem {
 public:
  explicit Hs35Problem(bool with_gradients = true) : with_gradients_(with_gradients) {}
  int num_variables() const override { return 3; }
  int num_constraints() const override { return 1; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector3d::Zero(); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector3d::Constant(10.0); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector3d::Constant(0.5); }
  std::string name() const override { return "hs35"; }
  double Objective(const Eigen::VectorXd& x) override {
    return 9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2] + 2.0 * x[0] * x[0] + 2.0 * x[1] * x[1] +
           x[2] * x[2] + 2.0 * x[0] * x[1] + 2.0 * x[0] * x[2];
  }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override {
    return Eigen::VectorXd::Constant(1, x[0] + x[1] + 2.0 * x[2] - 3.0);
  }
  bool HasGradients() const override { return with_gradients_; }
  Eigen::VectorXd ObjectiveGradient(const Eigen::VectorXd& x) override {
    return Eigen::Vector3d(-8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2],
                           -6.0 + 4.0 * x[1] + 2.0 * x[0], -4.0 + 2.0 * x[2] + 2.0 * x[0]);
  }
  Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd&) override {
    return Eigen::RowVector3d(1.0, 1.0, 2.0);
  }
  static Eigen::Vector3d Solution() { return Eigen::Vector3d(4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0); }
  static double OptimalObjective() { return 1.0 / 9.0; }

 private:
  bool with_gradients_;
};

/// Sampled-constraint problem shaped like the tuning layer's sampled-response
/// constraints: maximize x1 + x2 (f = -x1 - x2) subject to m = 1001 half-planes
/// g_k = cos(t_k) x1 + sin(t_k) x2 - 1 <= 0, t_k = k (π/2)/1000, k = 0..1000,
/// on [-2, 2]². The polygon's face for t_500 = π/4 is normal to the objective
/// gradient, so f* = -√2 exactly (analytic); x* lies on that face, within
/// tan(π/4000) ≈ 7.9e-4 of (1/√2, 1/√2). Evaluate() computes objective and
/// constraints together and counts its calls.
class SampledDiskProblem : public OptimizationProblem {
 public:
  static constexpr int kSamples = 1001;
  int num_variables() const override { return 2; }
  int num_constraints() const override { return kSamples; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector2d(-2.0, -2.0); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector2d(2.0, 2.0); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(0.0, 0.0); }
  std::string name() const override { return "sampled_disk"; }
  double Objective(const Eigen::VectorXd& x) override { return Evaluate(x).objective; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override { return Evaluate(x).constraints; }
  ProblemEvaluation Evaluate(const Eigen::VectorXd& x) override {
    ++evaluate_calls;
    ProblemEvaluation evaluation;
    evaluation.objective = -x[0] - x[1];
    evaluation.constraints.resize(kSamples);
    for (int k = 0; k < kSamples; ++k) {
      const double t = k * (M_PI / 2.0) / (kSamples - 1);
      evaluation.constraints[k] = std::cos(t) * x[0] + std::sin(t) * x[1] - 1.0;
    }
    return evaluation;
  }
  static double OptimalObjective() { return -std::sqrt(2.0); }
  long evaluate_calls = 0;
};

/// Infeasible: x1² + x2² - 1 <= 0 and 3 - x1 - x2 <= 0 cannot both hold (the
/// disk reaches only x1 + x2 = √2 < 3). f = x1² + x2² on [-5, 5]².
class InfeasibleProblem : public OptimizationProblem {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 2; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector2d(-5.0, -5.0); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector2d(5.0, 5.0); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(0.5, 0.5); }
  std::string name() const override { return "infeasible"; }
  double Objective(const Eigen::VectorXd& x) override { return x.squaredNorm(); }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override {
    return Eigen::Vector2d(x.squaredNorm() - 1.0, 3.0 - x[0] - x[1]);
  }
};

/// Wraps a problem and throws std::runtime_error(message) from the evaluation
/// number `throw_at` (1-based) on, counting Evaluate() calls; optionally from
/// the gradient instead.
class ThrowingProblem : public OptimizationProblem {
 public:
  enum class Where { kEvaluate, kGradient };
  ThrowingProblem(OptimizationProblem& inner, int throw_at, std::string message,
                  Where where = Where::kEvaluate)
      : inner_(inner), throw_at_(throw_at), message_(std::move(message)), where_(where) {}
  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  Eigen::VectorXd lower_bounds() const override { return inner_.lower_bounds(); }
  Eigen::VectorXd upper_bounds() const override { return inner_.upper_bounds(); }
  Eigen::VectorXd initial_point() const override { return inner_.initial_point(); }
  std::string name() const override { return "throwing_" + inner_.name(); }
  double Objective(const Eigen::VectorXd& x) override { return Evaluate(x).objective; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override { return Evaluate(x).constraints; }
  ProblemEvaluation Evaluate(const Eigen::VectorXd& x) override {
    ++calls;
    if (where_ == Where::kEvaluate && calls >= throw_at_) throw std::runtime_error(message_);
    return inner_.Evaluate(x);
  }
  bool HasGradients() const override { return inner_.HasGradients(); }
  Eigen::VectorXd ObjectiveGradient(const Eigen::VectorXd& x) override {
    if (where_ == Where::kGradient) throw std::runtime_error(message_);
    return inner_.ObjectiveGradient(x);
  }
  Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd& x) override {
    if (where_ == Where::kGradient) throw std::runtime_error(message_);
    return inner_.ConstraintJacobian(x);
  }
  int calls = 0;

 private:
  OptimizationProblem& inner_;
  int throw_at_;
  std::string message_;
  Where where_;
};

}  // namespace frlq::testing
