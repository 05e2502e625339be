#include "tune/tuning_verification.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "control/design_evaluation_json.h"
#include "core/input_error.h"
#include "tune/tuning_run.h"

namespace frlq {
namespace {

// The optimizer's view of the design part only: [0, 1] per free variable, the values of
// TuningProblem::EvaluateDesign (no epigraph variable, so the sample is over designs alone).
class DesignPartProblem final : public OptimizationProblem {
 public:
  explicit DesignPartProblem(TuningProblem& tuning)
      : tuning_(tuning), n_(tuning.design().num_free()) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return tuning_.num_design_constraints(); }
  Eigen::VectorXd lower_bounds() const override { return Eigen::VectorXd::Zero(n_); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::VectorXd::Ones(n_); }
  Eigen::VectorXd initial_point() const override { return tuning_.design().initial_point(); }
  std::string name() const override { return tuning_.name() + "_design_part"; }
  double Objective(const Eigen::VectorXd& x) override { return Evaluate(x).objective; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override { return Evaluate(x).constraints; }
  ProblemEvaluation Evaluate(const Eigen::VectorXd& x) override {
    return tuning_.EvaluateDesign(x);
  }

 private:
  TuningProblem& tuning_;
  int n_;
};

std::map<std::string, double> FreeValues(const DesignSpace& design, const Eigen::VectorXd& x) {
  const std::map<std::string, double> all = design.ToPhysical(x);
  std::map<std::string, double> out;
  for (const std::string& name : design.free_names()) out[name] = all.at(name);
  return out;
}

nlohmann::json DesignJson(const std::map<std::string, double>& values) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, value] : values) out[name] = JsonNumber(value);
  return out;
}

std::string Full(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

TuningVerification VerifyTuning(const TuningConfig& config, TuningProblem& problem,
                                const Eigen::VectorXd& optimizer_x) {
  Require(config.verification.enabled, "VerifyTuning: the config's verification is not enabled");
  const VerificationSettings& settings = config.verification;
  const DesignSpace& design = config.design;
  DesignPartProblem part(problem);

  GlobalVerificationOptions options;
  options.samples = settings.samples;
  options.seed = settings.seed;
  options.objective_tolerance = settings.objective_tolerance;
  options.constraint_tolerance = config.optimizer.constraint_tolerance;

  TuningVerification v;
  v.objective_reference = problem.objective_reference();
  v.objective_unit = ObjectiveUnit(config.objective);
  const Eigen::VectorXd design_x = problem.DesignPart(optimizer_x);
  v.summary = VerifyGlobalOptimum(part, design_x, options);
  v.optimizer_design = FreeValues(design, design_x);
  if (v.summary.best_sample.x.size() > 0) {
    v.best_sample_design = FreeValues(design, v.summary.best_sample.x);
  }

  if (settings.landscape_points > 0 && settings.landscape.size() == 2) {
    const std::vector<std::string> free = design.free_names();
    std::vector<int> index;
    for (const std::string& name : settings.landscape) {
      const auto it = std::find(free.begin(), free.end(), name);
      // The loader checked the names; a config built in code might not have.
      if (it == free.end()) {
        throw InputError(config.path, "verification.landscape", name, "a free design variable");
      }
      index.push_back(static_cast<int>(it - free.begin()));
      for (const DesignVariable& variable : design.variables()) {
        if (variable.name == name) v.landscape_scales.push_back(variable.scale);
      }
    }
    v.landscape_variables = settings.landscape;
    const auto landscape_start = std::chrono::steady_clock::now();
    v.landscape = ComputeLandscape(part, design_x, index[0], index[1], settings.landscape_points,
                                   options.constraint_tolerance);
    v.landscape_wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - landscape_start).count();
    // The axes in physical units, through the design space's own mapping.
    const auto axis = [&](int coordinate, const std::vector<double>& values) {
      std::vector<double> out;
      Eigen::VectorXd x = design_x;
      for (double value : values) {
        x[coordinate] = value;
        out.push_back(design.ToPhysical(x).at(free[coordinate]));
      }
      return out;
    };
    v.landscape_a_physical = axis(index[0], v.landscape->a_values);
    v.landscape_b_physical = axis(index[1], v.landscape->b_values);
  }
  return v;
}

nlohmann::json TuningVerification::ToJson() const {
  using nlohmann::json;
  const GlobalVerificationSummary& s = summary;
  const auto physical = [this](double relative) {
    return JsonNumber(relative * objective_reference);
  };
  const bool have_sample = s.best_sample.x.size() > 0;
  json landscape_json = nullptr;
  if (landscape) {
    // Best feasible grid point: a second, denser look along the two variables, judged by the
    // same rule as the sample.
    const double best = landscape->BestFeasibleObjective();
    const VerdictAndGap judged = JudgeAgainstOptimizer(s.optimizer, best, s.objective_tolerance);
    json scales = json::array();
    for (VariableScale scale : landscape_scales) {
      scales.push_back(scale == VariableScale::kLog ? "log" : "linear");
    }
    landscape_json =
        json{{"file", "landscape.csv"},
             {"variables", landscape_variables},
             {"scales", scales},
             {"points_per_axis", landscape->objective.rows()},
             {"feasible_points", landscape->FeasibleCount()},
             {"best_feasible_objective_value", std::isnan(best) ? json() : physical(best)},
             {"relative_gap", JsonNumber(judged.relative_gap)},
             {"verdict", ToString(judged.verdict)},
             {"others_fixed_at", "the optimizer's point"},
             {"wall_time_s", landscape_wall_time_s}};
  }
  return json{
      {"method", "latin_hypercube"},
      {"coordinates", "optimizer [0, 1] per free variable (log-scaled variables in log)"},
      {"samples", s.samples},
      {"seed", s.seed},
      {"dimension", s.dimension},
      {"constraint_tolerance", JsonNumber(s.constraint_tolerance)},
      {"objective_tolerance", JsonNumber(s.objective_tolerance)},
      {"feasible_samples", s.feasible_samples},
      {"non_finite_samples", s.non_finite_samples},
      {"objective_unit", objective_unit},
      {"optimizer_objective_value", physical(s.optimizer.objective)},
      {"optimizer_objective_relative", JsonNumber(s.optimizer.objective)},
      {"optimizer_max_constraint_violation", JsonNumber(s.optimizer.violation)},
      {"optimizer_feasible", s.optimizer.feasible},
      {"optimizer_design", DesignJson(optimizer_design)},
      {"best_sample_objective_value", have_sample ? physical(s.best_sample.objective) : json()},
      {"best_sample_objective_relative",
       have_sample ? JsonNumber(s.best_sample.objective) : json()},
      {"best_sample_max_constraint_violation",
       have_sample ? JsonNumber(s.best_sample.violation) : json()},
      {"best_sample_design", have_sample ? DesignJson(best_sample_design) : json()},
      {"relative_gap", JsonNumber(s.relative_gap)},
      {"verdict", ToString(s.verdict)},
      {"wall_time_s", s.wall_time_s},
      {"landscape", landscape_json},
      {"line", BriefReport()}};
}

std::string TuningVerification::LandscapeCsv() const {
  if (!landscape) return "";
  std::ostringstream out;
  out << landscape_variables[0] << "," << landscape_variables[1]
      << ",objective_relative,objective_value,max_constraint_violation,feasible\n";
  for (int i = 0; i < landscape->objective.rows(); ++i) {
    for (int j = 0; j < landscape->objective.cols(); ++j) {
      const double f = landscape->objective(i, j);
      out << Full(landscape_a_physical[i]) << "," << Full(landscape_b_physical[j]) << "," << Full(f)
          << "," << Full(f * objective_reference) << "," << Full(landscape->violation(i, j)) << ","
          << (landscape->Feasible(i, j) ? 1 : 0) << "\n";
    }
  }
  return out.str();
}

std::string TuningVerification::BriefReport() const {
  const GlobalVerificationSummary& s = summary;
  char best[160] = "no feasible sample";
  if (s.best_sample.x.size() > 0) {
    std::snprintf(best, sizeof best, "best feasible sample %.6g %s",
                  s.best_sample.objective * objective_reference, objective_unit.c_str());
  }
  char optimum[160];
  if (s.optimizer.feasible) {
    std::snprintf(optimum, sizeof optimum, "optimizer %.6g %s",
                  s.optimizer.objective * objective_reference, objective_unit.c_str());
  } else {
    std::snprintf(optimum, sizeof optimum, "optimizer's point infeasible (violation %.3g)",
                  s.optimizer.violation);
  }
  char gap[80] = "";
  if (std::isfinite(s.relative_gap)) {
    std::snprintf(gap, sizeof gap, " (sample better by %.3g %%)", 100.0 * s.relative_gap);
  }
  // Few feasible samples are weak evidence: said, so that the verdict is not over-read.
  const char* weak = s.feasible_samples < kFewFeasibleSamples
                         ? " (few feasible samples: weak evidence, raise the sample count)"
                         : "";
  char line[900];
  std::snprintf(line, sizeof line,
                "%s: %d Latin-hypercube samples (seed %llu) of the %d free variables, %d "
                "feasible (violation <= %.3g)%s; %s vs %s%s; objective tolerance %.3g %%; %.3g s",
                ToString(s.verdict), s.samples, static_cast<unsigned long long>(s.seed),
                s.dimension, s.feasible_samples, s.constraint_tolerance, weak, best, optimum, gap,
                100.0 * s.objective_tolerance, s.wall_time_s);
  std::string out = line;
  if (landscape) {
    const VerdictAndGap judged = JudgeAgainstOptimizer(
        s.optimizer, landscape->BestFeasibleObjective(), s.objective_tolerance);
    char compared[96] = "no feasible grid point compared";
    if (std::isfinite(judged.relative_gap)) {
      std::snprintf(compared, sizeof compared, "best grid point better by %.3g %%",
                    100.0 * judged.relative_gap);
    }
    char grid[400];
    std::snprintf(
        grid, sizeof grid, "; landscape over %s x %s: %d/%lld grid points feasible, %s -> %s",
        landscape_variables[0].c_str(), landscape_variables[1].c_str(), landscape->FeasibleCount(),
        static_cast<long long>(landscape->objective.size()), compared, ToString(judged.verdict));
    out += grid;
  }
  return out;
}

}  // namespace frlq
