#include "tune/pd_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/input_error.h"
#include "tune/optimizer.h"

namespace frlq {

const char* ToString(PdSearchMethod method) {
  return method == PdSearchMethod::kGrid ? "grid" : "optimizer";
}

namespace {

bool Invalid(std::string* error, const char* field, double value, const char* constraint) {
  if (error != nullptr) {
    std::ostringstream out;
    out << "PdSearchOptions." << field << " = " << value << ": " << constraint;
    *error = out.str();
  }
  return false;
}

bool ValidRange(double lo, double hi) {
  return std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && hi > lo;
}

// The optimizer accepts overshoot up to max + this (its constraint tolerance, 1e-9 on the
// constraint in percent): 1e-11 of the travel, far below anything a sampled step resolves. An
// offset that made "feasible" mean exactly <= max would leave COBYLA a constant positive
// constraint on overdamped gains when max = 0, which it reads as a violation it cannot reduce.
constexpr double kOptimizerConstraintTolerance = 1e-9;
constexpr double kOvershootTolerance = kOptimizerConstraintTolerance / 100.0;

// A candidate by the search's rule (the same for both methods, but for kOvershootTolerance).
bool IsCandidate(const DesignEvaluation& e, double max_overshoot_fraction) {
  return e.evaluated() && e.step.settling_time_absolute_s.has_value() &&
         e.step.overshoot_fraction <= max_overshoot_fraction;
}

// The criterion as an optimization problem over x in [0, 1]^2, the log-scaled gains
// (kp = kp_min (kp_max / kp_min)^x0, likewise kd). Objective |t_s - target| in seconds; one
// constraint, the overshoot above the allowed one in percent.
// Points that do not settle within the horizon get a settling time beyond the horizon growing
// with the final error (so that COBYLA is led back towards settling gains); unstable or failed
// loops a large finite penalty (COBYLA's linear models cannot take infinities).
class PdSearchProblem final : public OptimizationProblem {
 public:
  PdSearchProblem(const DesignEvaluator& evaluator, const PdSearchOptions& options)
      : evaluator_(evaluator), options_(options) {}

  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  Eigen::VectorXd lower_bounds() const override { return Eigen::Vector2d::Zero(); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::Vector2d::Ones(); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d::Constant(0.5); }
  std::string name() const override { return "pd_settling_target"; }
  double Objective(const Eigen::VectorXd& x) override { return Evaluate(x).objective; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override {
    return Evaluate(x).constraints;
  }

  double Kp(double x) const {
    return options_.kp_min * std::pow(options_.kp_max / options_.kp_min, std::clamp(x, 0.0, 1.0));
  }
  double Kd(double x) const {
    return options_.kd_min * std::pow(options_.kd_max / options_.kd_min, std::clamp(x, 0.0, 1.0));
  }

  ProblemEvaluation Evaluate(const Eigen::VectorXd& x) override {
    const DesignEvaluation e = evaluator_.EvaluatePd(Kp(x[0]), Kd(x[1]));
    ProblemEvaluation out;
    out.constraints.resize(1);
    const double horizon = evaluator_.options().horizon_s;
    if (!e.evaluated()) {
      constexpr double kPenalty = 1e3;
      out.objective = kPenalty * std::max(1.0, horizon);
      out.constraints[0] = kPenalty;
      return out;
    }
    const double target = options_.target_settling_s;
    out.objective = e.step.settling_time_absolute_s
                        ? std::abs(*e.step.settling_time_absolute_s - target)
                        : std::abs(horizon - target) +
                              e.step.steady_state_error / std::max(std::abs(e.step.target), 1e-300);
    out.constraints[0] =
        100.0 * (e.step.overshoot_fraction - options_.max_overshoot_fraction);
    return out;
  }

 private:
  const DesignEvaluator& evaluator_;
  const PdSearchOptions& options_;
};

void FillFromEvaluation(const DesignEvaluation& e, const PdSearchOptions& options,
                        double overshoot_tolerance, PdSearchResult& r) {
  r.found = IsCandidate(e, options.max_overshoot_fraction + overshoot_tolerance);
  if (!r.found) return;
  r.settling_time_s = *e.step.settling_time_absolute_s;
  r.distance_s = std::abs(r.settling_time_s - options.target_settling_s);
  r.overshoot_fraction = e.step.overshoot_fraction;
}

PdSearchResult SearchGrid(const DesignEvaluator& evaluator, const PdSearchOptions& options) {
  PdSearchResult r;
  r.method = PdSearchMethod::kGrid;
  const auto grid = [](double lo, double hi, int count) {
    std::vector<double> values;
    for (int i = 0; i < count; ++i) values.push_back(lo * std::pow(hi / lo, i / (count - 1.0)));
    return values;
  };
  double best = std::numeric_limits<double>::infinity();
  for (double kp : grid(options.kp_min, options.kp_max, options.kp_count)) {
    for (double kd : grid(options.kd_min, options.kd_max, options.kd_count)) {
      const DesignEvaluation e = evaluator.EvaluatePd(kp, kd);
      ++r.evaluations;
      if (!IsCandidate(e, options.max_overshoot_fraction)) continue;
      const double distance = std::abs(*e.step.settling_time_absolute_s - options.target_settling_s);
      if (distance < best) {
        best = distance;
        r.kp_per_m = kp;
        r.kd_per_m_s = kd;
        FillFromEvaluation(e, options, 0.0, r);
      }
    }
  }
  // A grid has no convergence test: it ends when its points are used up.
  r.termination = TerminationType::kMaxEvaluations;
  r.message = "the grid's " + std::to_string(r.evaluations) +
              " points searched (a grid has no convergence test)";
  if (!r.found) r.message += "; none settles with overshoot <= the allowed fraction";
  return r;
}

PdSearchResult SearchOptimizer(const DesignEvaluator& evaluator, const PdSearchOptions& options) {
  PdSearchResult r;
  r.method = PdSearchMethod::kOptimizer;
  OptimizerOptions o;
  o.seed = options.seed;
  o.num_starts = options.num_starts;
  o.max_evaluations = options.max_evaluations;
  o.record_history = false;
  o.objective_stop_value = options.settling_tolerance_s;
  // x in [0, 1] spans the gain range in log scale: 1e-6 of it is a relative gain change of
  // ~1e-5 over the canonical ranges, far below what moves the settling time by the tolerance.
  o.x_relative_tolerance = 0.0;
  o.x_absolute_tolerance = 1e-6;
  o.f_relative_tolerance = 0.0;
  o.f_absolute_tolerance = 0.1 * options.settling_tolerance_s;
  o.constraint_tolerance = kOptimizerConstraintTolerance;
  NLoptOptions n;
  n.global_algorithm = "none";
  n.local_algorithm = "COBYLA";
  n.local_max_evaluations = options.max_evaluations;
  // A quarter of the log box: COBYLA's first simplex spans the region a PD's settling time
  // changes most in, from any start.
  n.local_initial_step_fraction = 0.25;
  // Restarts confirm a point the target was not met at (the closest reachable point); the
  // improvement they must stay below is the settling tolerance, in seconds.
  n.polish_tolerance = options.settling_tolerance_s;
  PdSearchProblem problem(evaluator, options);
  const OptimizationSummary s = MakeOptimizer("nlopt", o, n)->Minimize(problem);
  r.evaluations = s.num_evaluations;
  r.num_starts = static_cast<int>(s.starts.size());
  r.num_converged_starts = s.num_converged_starts;
  r.termination = s.termination;
  if (s.x.size() == 2) {
    r.kp_per_m = problem.Kp(s.x[0]);
    r.kd_per_m_s = problem.Kd(s.x[1]);
    FillFromEvaluation(evaluator.EvaluatePd(r.kp_per_m, r.kd_per_m_s), options,
                       kOvershootTolerance, r);
  }
  // Spread of the starts' optima in decades of gain (the problem's x times the decades).
  const double kp_decades = std::log10(options.kp_max / options.kp_min);
  const double kd_decades = std::log10(options.kd_max / options.kd_min);
  if (r.found && s.best_start >= 0) {
    double spread = 0.0;
    for (const StartResult& start : s.starts) {
      if (!start.feasible || start.x.size() != 2) continue;
      spread = std::max({spread, std::abs(start.x[0] - s.x[0]) * kp_decades,
                         std::abs(start.x[1] - s.x[1]) * kd_decades});
    }
    r.start_spread_log10 = spread;
  }
  r.message = s.message;
  if (!r.found) {
    r.message += "; no gains within the bounds settle with overshoot <= the allowed fraction";
  } else if (r.distance_s > options.settling_tolerance_s) {
    r.message += "; the target settling time is not reachable within the bounds: the closest";
  }
  return r;
}

std::string Format(double value, const char* format = "%.4g") {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

}  // namespace

bool PdSearchOptions::IsValid(std::string* error) const {
  if (!ValidRange(kp_min, kp_max)) {
    return Invalid(error, "kp_min/kp_max", kp_min, "0 < kp_min < kp_max, finite");
  }
  if (!ValidRange(kd_min, kd_max)) {
    return Invalid(error, "kd_min/kd_max", kd_min, "0 < kd_min < kd_max, finite");
  }
  if (!(target_settling_s > 0.0) || !std::isfinite(target_settling_s)) {
    return Invalid(error, "target_settling_s", target_settling_s, "must be finite and > 0");
  }
  if (!(max_overshoot_fraction >= 0.0) || !std::isfinite(max_overshoot_fraction)) {
    return Invalid(error, "max_overshoot_fraction", max_overshoot_fraction,
                   "must be finite and >= 0");
  }
  if (method == PdSearchMethod::kGrid && (kp_count < 2 || kd_count < 2)) {
    return Invalid(error, "kp_count/kd_count", std::min(kp_count, kd_count), "must be >= 2");
  }
  if (!(settling_tolerance_s > 0.0 && settling_tolerance_s < target_settling_s)) {
    return Invalid(error, "settling_tolerance_s", settling_tolerance_s,
                   "must be in (0, target_settling_s)");
  }
  if (num_starts < 1 || num_starts > 100) {
    return Invalid(error, "num_starts", num_starts, "must be in [1, 100]");
  }
  if (max_evaluations < 1) return Invalid(error, "max_evaluations", max_evaluations, "must be >= 1");
  return true;
}

std::string PdSearchResult::BriefReport() const {
  std::string line = method == PdSearchMethod::kGrid
                         ? "grid"
                         : "optimizer (COBYLA x" + std::to_string(num_starts) + ")";
  line += std::string(": ") + ToString(termination);
  if (found) {
    line += ", Kp " + Format(kp_per_m) + " V/m, Kd " + Format(kd_per_m_s) + " V s/m, settling " +
            Format(settling_time_s) + " s (|t_s - target| " + Format(distance_s, "%.2g") + " s)";
  } else {
    line += ", no candidate";
  }
  return line + ", " + std::to_string(evaluations) + " evaluations";
}

PdSearchResult SearchPdGains(const DesignEvaluator& evaluator, const PdSearchOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "SearchPdGains: " + error);
  return options.method == PdSearchMethod::kGrid ? SearchGrid(evaluator, options)
                                                 : SearchOptimizer(evaluator, options);
}

}  // namespace frlq
