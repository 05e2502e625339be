#include "tune/global_verification.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/input_error.h"
#include "tune/latin_hypercube.h"

namespace frlq {
namespace {

constexpr int kMaxSamples = 100000;
constexpr double kTiny = 1e-300;

bool Invalid(std::string* error, const std::string& message) {
  if (error != nullptr) *error = "GlobalVerificationOptions: " + message;
  return false;
}

void RequireFiniteBox(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                      const std::string& what) {
  for (Eigen::Index j = 0; j < lower.size(); ++j) {
    Require(std::isfinite(lower[j]) && std::isfinite(upper[j]) && lower[j] <= upper[j],
            what + ": bounds of coordinate " + std::to_string(j) + " are [" +
                std::to_string(lower[j]) + ", " + std::to_string(upper[j]) +
                "], expected finite with lower <= upper");
  }
}

// Evaluates x and judges it as the optimizers do (a non-finite objective is never feasible,
// non-finite constraint values count as an infinite violation).
VerifiedPoint EvaluatePoint(OptimizationProblem& problem, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                            double constraint_tolerance) {
  const ProblemEvaluation e = problem.Evaluate(x);
  VerifiedPoint p;
  p.x = x;
  p.objective = e.objective;
  p.violation = e.constraints.allFinite() ? MaxConstraintViolation(e.constraints, x, lower, upper)
                                          : std::numeric_limits<double>::infinity();
  p.feasible = std::isfinite(p.objective) && p.violation <= constraint_tolerance;
  return p;
}

}  // namespace

bool GlobalVerificationOptions::IsValid(std::string* error) const {
  if (samples < 1 || samples > kMaxSamples) {
    return Invalid(error, "samples = " + std::to_string(samples) + ", expected an integer in [1, " +
                              std::to_string(kMaxSamples) + "]");
  }
  if (!(objective_tolerance >= 0.0 && objective_tolerance < 1.0)) {
    return Invalid(error, "objective_tolerance = " + std::to_string(objective_tolerance) +
                              ", expected a number in [0, 1)");
  }
  if (!(constraint_tolerance >= 0.0) || !std::isfinite(constraint_tolerance)) {
    return Invalid(error, "constraint_tolerance = " + std::to_string(constraint_tolerance) +
                              ", expected a finite number >= 0");
  }
  return true;
}

const char* ToString(VerificationVerdict verdict) {
  switch (verdict) {
    case VerificationVerdict::kOptimizerBest:
      return "optimizer_best";
    case VerificationVerdict::kSampleBetter:
      return "sample_better";
    case VerificationVerdict::kNoFeasiblePoint:
      return "no_feasible_point";
  }
  return "?";
}

std::string GlobalVerificationSummary::BriefReport() const {
  char best[128] = "no feasible sample";
  if (best_sample.x.size() > 0) {
    std::snprintf(best, sizeof best, "best sample f=%.6g", best_sample.objective);
  }
  char optimum[160];
  if (optimizer.feasible) {
    std::snprintf(optimum, sizeof optimum, "optimizer f=%.6g", optimizer.objective);
  } else {
    std::snprintf(optimum, sizeof optimum, "optimizer point infeasible (violation %.3g)",
                  optimizer.violation);
  }
  char gap[64] = "";
  if (std::isfinite(relative_gap)) {
    // Shown as how much better the sample is (negative: the optimizer's point is better).
    std::snprintf(gap, sizeof gap, ", sample better by %.3g %%", 100.0 * relative_gap);
  }
  char line[640];
  std::snprintf(line, sizeof line,
                "%d Latin-hypercube samples (seed %llu, %d-d), %d feasible (violation <= %.3g)%s: "
                "%s vs %s%s -> %s (objective tolerance %.3g %%), %.3g s",
                samples, static_cast<unsigned long long>(seed), dimension, feasible_samples,
                constraint_tolerance,
                non_finite_samples > 0
                    ? (", " + std::to_string(non_finite_samples) + " not finite").c_str()
                    : "",
                best, optimum, gap, ToString(verdict), 100.0 * objective_tolerance, wall_time_s);
  return line;
}

VerdictAndGap JudgeAgainstOptimizer(const VerifiedPoint& optimizer, double best_feasible_objective,
                                    double objective_tolerance) {
  VerdictAndGap out;
  const bool have_candidate = !std::isnan(best_feasible_objective);
  if (optimizer.feasible && have_candidate) {
    const double scale = std::max(std::abs(optimizer.objective), kTiny);
    out.relative_gap = (optimizer.objective - best_feasible_objective) / scale;
    out.verdict = out.relative_gap > objective_tolerance ? VerificationVerdict::kSampleBetter
                                                         : VerificationVerdict::kOptimizerBest;
  } else if (optimizer.feasible) {
    out.verdict = VerificationVerdict::kOptimizerBest;  // no candidate is even feasible
  } else {
    out.verdict =
        have_candidate ? VerificationVerdict::kSampleBetter : VerificationVerdict::kNoFeasiblePoint;
  }
  return out;
}

GlobalVerificationSummary VerifyGlobalOptimum(OptimizationProblem& problem,
                                              const Eigen::Ref<const Eigen::VectorXd>& optimum,
                                              const GlobalVerificationOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  const auto start = std::chrono::steady_clock::now();
  const int n = problem.num_variables();
  Require(optimum.size() == n, "VerifyGlobalOptimum: optimum has size " +
                                   std::to_string(optimum.size()) + ", expected " +
                                   std::to_string(n));
  const Eigen::VectorXd lower = problem.lower_bounds();
  const Eigen::VectorXd upper = problem.upper_bounds();
  RequireFiniteBox(lower, upper, "VerifyGlobalOptimum");

  GlobalVerificationSummary s;
  s.samples = options.samples;
  s.seed = options.seed;
  s.dimension = n;
  s.objective_tolerance = options.objective_tolerance;
  s.constraint_tolerance = options.constraint_tolerance;
  s.optimizer = EvaluatePoint(problem, optimum, lower, upper, options.constraint_tolerance);

  // The whole sample at once (one d x N matrix), mapped into the box column by column through
  // one reused point.
  const Eigen::MatrixXd unit = LatinHypercubeSample(n, options.samples, options.seed);
  const Eigen::VectorXd width = upper - lower;
  Eigen::VectorXd x(n);
  for (int k = 0; k < options.samples; ++k) {
    x = lower + width.cwiseProduct(unit.col(k));
    const ProblemEvaluation e = problem.Evaluate(x);
    const bool finite = std::isfinite(e.objective) && e.constraints.allFinite();
    if (!finite) ++s.non_finite_samples;
    const double violation = finite ? MaxConstraintViolation(e.constraints, x, lower, upper)
                                    : std::numeric_limits<double>::infinity();
    if (!(finite && violation <= options.constraint_tolerance)) continue;
    ++s.feasible_samples;
    if (s.best_sample.x.size() == 0 || e.objective < s.best_sample.objective) {
      s.best_sample.x = x;
      s.best_sample.objective = e.objective;
      s.best_sample.violation = violation;
      s.best_sample.feasible = true;
    }
  }

  const VerdictAndGap judged =
      JudgeAgainstOptimizer(s.optimizer,
                            s.best_sample.x.size() > 0 ? s.best_sample.objective
                                                       : std::numeric_limits<double>::quiet_NaN(),
                            options.objective_tolerance);
  s.verdict = judged.verdict;
  s.relative_gap = judged.relative_gap;
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

bool Landscape::Feasible(int i, int j) const {
  return std::isfinite(objective(i, j)) && violation(i, j) <= constraint_tolerance;
}

int Landscape::FeasibleCount() const {
  int count = 0;
  for (int i = 0; i < objective.rows(); ++i) {
    for (int j = 0; j < objective.cols(); ++j) count += Feasible(i, j) ? 1 : 0;
  }
  return count;
}

double Landscape::BestFeasibleObjective() const {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < objective.rows(); ++i) {
    for (int j = 0; j < objective.cols(); ++j) {
      if (Feasible(i, j) && !(objective(i, j) >= best)) best = objective(i, j);
    }
  }
  return best;
}

Landscape ComputeLandscape(OptimizationProblem& problem,
                           const Eigen::Ref<const Eigen::VectorXd>& center, int variable_a,
                           int variable_b, int points, double constraint_tolerance) {
  const int n = problem.num_variables();
  Require(center.size() == n, "ComputeLandscape: center has size " + std::to_string(center.size()) +
                                  ", expected " + std::to_string(n));
  Require(variable_a >= 0 && variable_a < n && variable_b >= 0 && variable_b < n &&
              variable_a != variable_b,
          "ComputeLandscape: coordinates " + std::to_string(variable_a) + " and " +
              std::to_string(variable_b) + ", expected two different ones in [0, " +
              std::to_string(n) + ")");
  Require(points >= 2, "ComputeLandscape: points = " + std::to_string(points) + ", expected >= 2");
  const Eigen::VectorXd lower = problem.lower_bounds();
  const Eigen::VectorXd upper = problem.upper_bounds();
  RequireFiniteBox(lower, upper, "ComputeLandscape");

  Landscape l;
  l.variable_a = variable_a;
  l.variable_b = variable_b;
  l.constraint_tolerance = constraint_tolerance;
  l.center = center;
  const auto grid = [&](int j) {
    std::vector<double> values(points);
    for (int k = 0; k < points; ++k) {
      values[k] = lower[j] + (upper[j] - lower[j]) * k / (points - 1);
    }
    values.back() = upper[j];  // exactly, whatever the rounding of the last step
    return values;
  };
  l.a_values = grid(variable_a);
  l.b_values = grid(variable_b);
  l.objective.resize(points, points);
  l.violation.resize(points, points);
  Eigen::VectorXd x = center;
  for (int i = 0; i < points; ++i) {
    for (int j = 0; j < points; ++j) {
      x[variable_a] = l.a_values[i];
      x[variable_b] = l.b_values[j];
      const VerifiedPoint p = EvaluatePoint(problem, x, lower, upper, constraint_tolerance);
      l.objective(i, j) = p.objective;
      l.violation(i, j) = p.violation;
    }
  }
  return l;
}

}  // namespace frlq
