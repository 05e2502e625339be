#include "tune/tuning_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

#include "control/controller.h"
#include "control/feedback_signal_check.h"
#include "core/input_error.h"
#include "core/result_directory.h"
#include "model/problem.h"
#include "tune/identified_uncertainty.h"
#include "tune/nonlinear_tuning_result.h"
#include "tune/optimizer.h"
#include "tune/result_json.h"

namespace frlq {

const char* ToString(TuningStatus status) {
  switch (status) {
    case TuningStatus::kSpecMet:
      return "spec_met";
    case TuningStatus::kSpecNotMet:
      return "spec_not_met";
    case TuningStatus::kOptimizerFailed:
      return "optimizer_failed";
    case TuningStatus::kNotConverged:
      return "not_converged";
  }
  return "?";
}

std::string RobustnessValidation::Line() const {
  std::string fixed;
  for (const std::string& name : not_sampled) fixed += (fixed.empty() ? "" : ", ") + name;
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "spec met on %d/%d plausible plants (%d independent draws from %s%s%s), worst "
                "settling %.4g s, worst overshoot %.3g, worst peak command %.4g",
                spec_met, plants, draws, identification_file.c_str(),
                fixed.empty() ? "" : "; not determined by the data, held fixed: ", fixed.c_str(),
                worst_settling_time_s, worst_overshoot_fraction, worst_peak_command);
  return buffer;
}

namespace {

// Wall-clock seconds since the last Lap() (or construction).
class StageClock {
 public:
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return seconds;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

RobustnessValidation ValidateOnIdentifiedUncertainty(const TuningConfig& config,
                                                     const TuningProblem& tuning, const Spec& spec,
                                                     const StateSpace& design_model,
                                                     const Eigen::VectorXd& x) {
  RobustnessValidation v;
  v.identification_file = config.models.identification_file;
  v.seed = ValidationSeed(config);
  v.draws = config.models.validation_sample_count;
  v.not_sampled = LoadIdentifiedUncertainty(config.models.identification_file, config.path,
                                            "models.from_identification.file")
                      .unsampled_names();
  // The verdict of `frlq evaluate` (the spec, margins included), without time series, in one
  // evaluation per plant. (Until 2026-12-18 in two passes, margins only for the plants whose
  // step items passed, because an evaluator with margins then cost ~4 ms to build. Since the
  // margin grid comes from the block-diagonal form that is far less, and with a robust design
  // nearly every plant passes the step items, so the second pass built a second evaluator for
  // almost every plant: on the backed-off robust config, 600 of 600 plants, the stage took
  // 0.21 s in two passes at load 5 and takes 0.12 s in one at load 3; on a design that fails
  // most plants the two passes were cheaper.) The FRLQ controller does not depend on the plant:
  // it is synthesized once, as in TuningProblem::EvaluateOnEveryModel.
  EvaluationOptions options = MakeEvaluationOptions(config, spec);
  options.compute_margins = true;
  options.record_time_series = false;
  options.record_poles = false;
  const Eigen::VectorXd design_x = tuning.DesignPart(x);
  const bool pd = config.design.controller() == ControllerKind::kPd;
  std::optional<FrlqSynthesis> synthesis;
  if (!pd) {
    synthesis = SynthesizeFrlq(design_model, config.design.ToWeights(design_x), options.synthesis);
  }
  const auto evaluate = [&](const DesignEvaluator& evaluator) {
    if (pd) {
      const PdGains gains = config.design.ToPdGains(design_x);
      return evaluator.EvaluatePd(gains.kp_per_m, gains.kd_per_m_s);
    }
    if (!synthesis->ok()) return evaluator.Evaluate(config.design.ToWeights(design_x));
    DesignEvaluation e = evaluator.EvaluateController(synthesis->controller, "frlq");
    e.K = synthesis->K;
    e.weights = config.design.ToWeights(design_x);
    return e;
  };
  for (const TruthModel& m : BuildValidationModels(config)) {
    const DesignEvaluation e = evaluate(DesignEvaluator(m.plant, design_model, spec, options));
    ++v.plants;
    if (e.ok()) ++v.spec_met;
    const double settling = e.evaluated() && e.step.settling_time_absolute_s
                                ? *e.step.settling_time_absolute_s
                                : std::numeric_limits<double>::infinity();
    v.worst_settling_time_s = std::max(v.worst_settling_time_s, settling);
    if (e.evaluated()) {
      v.worst_overshoot_fraction = std::max(v.worst_overshoot_fraction, e.step.overshoot_fraction);
      v.worst_peak_command = std::max(v.worst_peak_command, e.step.peak_input);
    }
    v.worst_objective_metric = std::max(v.worst_objective_metric, tuning.ObjectiveMetric(e));
  }
  return v;
}

}  // namespace

TuningOutcome RunTuning(const TuningConfig& config, const TuningRunOptions& run_options) {
  TuningOutcome outcome;
  StageClock clock;
  const auto lap = [&](const char* stage) {
    outcome.stage_wall_time_s.emplace_back(stage, clock.Lap());
  };
  const Problem problem = LoadProblem(config.problem_directory);
  const std::string design_name =
      config.design_model.empty() ? problem.default_design_model : config.design_model;
  const auto design_it = problem.design_models.find(design_name);
  if (design_it == problem.design_models.end()) {
    throw InputError(config.path, "design_model", design_name,
                     "a design model of " + problem.directory + "/design_model.yaml");
  }
  outcome.models = BuildTruthModels(config);
  const FeedbackSignals signals = MakeEvaluationOptions(config, problem.spec).signals;
  for (const TruthModel& m : outcome.models) {
    if (const auto unknown = FindUnknownFeedbackSignal(signals, m.plant)) {
      throw InputError(config.path, "evaluation." + unknown->key, unknown->name,
                       "an output of the truth model " + problem.truth.file() + ": one of " +
                           unknown->known_names + " (the signal names default to " +
                           problem.directory + "/spec.yaml's signals)");
    }
  }
  outcome.tightened = config.constraints.tightened;
  if (config.design.r_and_q_both_free()) {
    outcome.warnings.push_back(
        "r and q are both free, but only q/r^2 changes the optimal gain: the search is "
        "degenerate along r -> c r, q -> c^2 q");
  }

  lap("truth_models");
  TuningProblem tuning(config, outcome.models, design_it->second, problem.spec);
  outcome.objective_reference = tuning.objective_reference();
  outcome.constraint_rows = tuning.num_constraints();
  outcome.constraint_window_s =
      config.formulation == ConstraintFormulation::kSampled ? EffectiveConstraintWindowS(config)
                                                            : 0.0;
  lap("problem");

  OptimizerOptions options = config.optimizer;
  options.progress_callback = run_options.progress;
  std::unique_ptr<Optimizer> optimizer =
      MakeOptimizer(config.backend, options, config.nlopt, config.ipopt);
  outcome.summary = optimizer->Minimize(tuning);
  lap("optimizer");

  if (outcome.summary.x.size() != tuning.num_variables()) {
    outcome.status = TuningStatus::kOptimizerFailed;
    outcome.message = "the optimizer returned no point: " + outcome.summary.message;
    return outcome;
  }
  const Eigen::VectorXd design_x = tuning.DesignPart(outcome.summary.x);
  outcome.design_values = config.design.ToPhysical(design_x);
  outcome.evaluations = tuning.EvaluateInDetail(outcome.summary.x);
  // Two verdicts: the problem's spec (the evaluators judge against spec.yaml itself, as every
  // other command does) and the config's tightened constraints, which imply the spec.
  outcome.worst_objective_metric = 0.0;
  outcome.spec_met_on_all_models = !outcome.evaluations.empty();
  outcome.constraints_met_on_all_models = !outcome.evaluations.empty();
  for (const DesignEvaluation& e : outcome.evaluations) {
    outcome.spec_met_on_all_models = outcome.spec_met_on_all_models && e.ok();
    outcome.constraints_met_on_all_models =
        outcome.constraints_met_on_all_models && MeetsConstraints(e, config.constraints);
    outcome.worst_objective_metric =
        std::max(outcome.worst_objective_metric, tuning.ObjectiveMetric(e));
  }
  lap("detailed_evaluation");
  if (!config.models.identification_file.empty() && config.models.validation_sample_count > 0) {
    outcome.validation = ValidateOnIdentifiedUncertainty(config, tuning, problem.spec,
                                                         design_it->second, outcome.summary.x);
    lap("validation");
  }
  if (config.verification.enabled) {
    outcome.verification = VerifyTuning(config, tuning, outcome.summary.x);
    lap("verification");
  }
  const bool all_met = outcome.spec_met_on_all_models && outcome.constraints_met_on_all_models;
  // Designs the evaluator refused (non-finite objective or violation in the history). The
  // stability of the truth loops is not a constraint row: an optimum on the stability boundary
  // (no margin constraint on a plant whose unmodelled modes limit the gain) shows up as many
  // refused trial points and a local method that cannot converge along that hidden boundary.
  for (const HistoryEntry& h : outcome.summary.history) {
    if (!std::isfinite(h.objective) || !std::isfinite(h.constraint_violation)) {
      ++outcome.refused_evaluations;
    }
  }
  const std::int64_t recorded = static_cast<std::int64_t>(outcome.summary.history.size());
  const bool many_refused = recorded > 0 && 20 * outcome.refused_evaluations >= recorded;
  std::string refused_hint;
  if (many_refused) {
    refused_hint = std::to_string(outcome.refused_evaluations) + " of " +
                   std::to_string(recorded) +
                   " evaluations were designs the evaluator refused (no stabilizing synthesis or "
                   "a closed loop unstable on a truth model): the search ran into the stability "
                   "boundary, which no constraint row describes; margin constraints "
                   "(constraints.phase_margin_deg_min, constraints.gain_margin_db_min) keep the "
                   "design away from it";
    outcome.warnings.push_back(refused_hint);
  }
  const bool stopped_on_budget = outcome.summary.termination == TerminationType::kMaxEvaluations ||
                                 outcome.summary.termination == TerminationType::kMaxTime;
  if (outcome.summary.termination == TerminationType::kInfeasible) {
    // The search ran to completion but no design met every constraint: a verdict on the design
    // space (e.g. a PD within the command limit), not an optimizer failure.
    outcome.status = TuningStatus::kSpecNotMet;
    outcome.message = "no design in the search space meets every constraint; least violation " +
                      std::to_string(outcome.summary.max_constraint_violation) + " (" +
                      outcome.summary.BriefReport() + ")";
  } else if (!outcome.summary.IsUsable()) {
    outcome.status = TuningStatus::kOptimizerFailed;
    outcome.message = "optimizer: " + outcome.summary.BriefReport();
  } else if (stopped_on_budget) {
    // Two verdicts, kept apart: the best design's spec verdict (spec_met in result.json) and the
    // optimizer's, which did not converge; the status is the failure (exit 1).
    outcome.status = TuningStatus::kNotConverged;
    outcome.message =
        std::string("the optimizer stopped on its budget (") +
        ToString(outcome.summary.termination) +
        ") before converging, so the best design found is not shown to be the optimum; it " +
        (all_met ? "meets the spec on all " + std::to_string(outcome.models.size()) +
                       " truth models"
         : outcome.spec_met_on_all_models
             ? std::string("meets the spec but not the config's tightened limits on at least "
                           "one truth model")
             : std::string("violates the spec on at least one truth model")) +
        " (raise optimizer.max_evaluations or max_time_s" +
        (many_refused ? "; " + refused_hint : std::string()) + ")";
  } else if (all_met) {
    outcome.status = TuningStatus::kSpecMet;
    outcome.message = "spec met on all " + std::to_string(outcome.models.size()) + " truth models";
  } else {
    outcome.status = TuningStatus::kSpecNotMet;
    outcome.message = outcome.spec_met_on_all_models
                          ? "best design meets the spec but not the config's tightened limits "
                            "on at least one truth model"
                          : "best design violates the spec on at least one truth model";
  }
  return outcome;
}

bool MeetsConstraints(const DesignEvaluation& e, const TuningConstraints& c) {
  if (!e.evaluated()) return false;
  const StepMetrics& m = e.step;
  if (!m.settling_time_absolute_s || *m.settling_time_absolute_s > c.settling_time_s) return false;
  if (m.overshoot_fraction > c.overshoot_fraction_max) return false;
  if (m.steady_state_error > c.steady_state_error_max_m) return false;
  if (c.command_limit && m.peak_input > *c.command_limit) return false;
  if (c.phase_margin_deg_min &&
      !(e.margins && e.margins->phase_margin_deg >= *c.phase_margin_deg_min)) {
    return false;
  }
  if (c.gain_margin_db_min && !(e.margins && e.margins->gain_margin_db >= *c.gain_margin_db_min)) {
    return false;
  }
  // The settling band may be tightened too: the settling time above is in the spec's band, so
  // a tighter band is checked on the recorded response (only then: with the spec's band the
  // settling time above is the verdict, as in every other command).
  const bool band_tightened =
      std::any_of(c.tightened.begin(), c.tightened.end(),
                  [](const TightenedLimit& t) { return t.key == "settling_band_m"; });
  if (band_tightened && e.time_s.size() > 0) {
    for (Eigen::Index k = 0; k < e.time_s.size(); ++k) {
      if (e.time_s[k] >= c.settling_time_s - 1e-12 &&
          std::abs(e.position_m[k] - m.target) > c.settling_band_m) {
        return false;
      }
    }
  }
  return true;
}

nlohmann::json TuningOutcome::ToJson(const TuningConfig& config) const {
  using nlohmann::json;
  json design = json::object();
  for (const auto& [name, value] : design_values) design[name] = JsonNumber(value);
  if (config.design.controller() == ControllerKind::kFrlq && design_values.count("alpha_s") &&
      design_values.count("beta_over_alpha")) {
    design["beta_s"] =
        JsonNumber(design_values.at("alpha_s") * design_values.at("beta_over_alpha"));
  }
  json evaluations_json = json::array();
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    json e = frlq::ToJson(evaluations[i]);
    e["model"] = models[i].label;
    json swept = json::object();
    for (const auto& [name, value] : models[i].swept_values) swept[name] = JsonNumber(value);
    e["swept_parameters"] = swept;
    e["parameter_sample"] = models[i].parameter_sample;
    evaluations_json.push_back(e);
  }
  json tightened_json = json::array();
  for (const TightenedLimit& t : tightened) {
    tightened_json.push_back({{"key", t.key},
                              {"spec_value", t.spec_value ? JsonNumber(*t.spec_value) : json()},
                              {"config_value", JsonNumber(t.config_value)}});
  }
  json warnings_json = warnings;
  json validation_json = nullptr;
  if (validation) {
    validation_json = json{{"identification_file", validation->identification_file},
                           {"seed", validation->seed},
                           {"draws", validation->draws},
                           {"plants", validation->plants},
                           {"spec_met", validation->spec_met},
                           {"yield_fraction", validation->plants > 0
                                                  ? JsonNumber(static_cast<double>(
                                                                   validation->spec_met) /
                                                               validation->plants)
                                                  : json()},
                           {"worst_settling_time_s", JsonNumber(validation->worst_settling_time_s)},
                           {"worst_overshoot_fraction",
                            JsonNumber(validation->worst_overshoot_fraction)},
                           {"worst_peak_command", JsonNumber(validation->worst_peak_command)},
                           {"worst_objective_value", JsonNumber(validation->worst_objective_metric)},
                           {"not_sampled", validation->not_sampled},
                           {"line", validation->Line()}};
  }
  json stages = json::object();
  for (const auto& [stage, seconds] : stage_wall_time_s) stages[stage] = JsonNumber(seconds);
  return json{{"schema", "frlq.tuning_result"},
              {"schema_version", kTuningResultSchemaVersion},
              {"status", ToString(status)},
              {"spec_met", spec_met_on_all_models},
              {"constraints_met", constraints_met_on_all_models},
              {"refused_evaluations", refused_evaluations},
              {"tightened_limits", tightened_json},
              {"message", message},
              {"problem", config.problem_directory},
              {"controller", ToString(config.design.controller())},
              {"objective", ToString(config.objective)},
              {"formulation", ToString(config.formulation)},
              {"constraint_rows", constraint_rows},
              {"constraint_window_s", JsonNumber(constraint_window_s)},
              {"stage_wall_time_s", stages},
              {"objective_value", JsonNumber(worst_objective_metric)},
              {"objective_unit", ObjectiveUnit(config.objective)},
              {"objective_reference", JsonNumber(objective_reference)},
              {"design", design},
              {"worst_case", WorstCaseJson(evaluations)},
              {"evaluations", evaluations_json},
              {"optimizer", frlq::ToJson(summary)},
              {"robustness_validation", validation_json},
              {"verification", verification ? verification->ToJson() : json()},
              {"warnings", warnings_json}};
}

const char* ObjectiveUnit(TuningObjective objective) {
  switch (objective) {
    case TuningObjective::kSettlingTime:
      return "s";
    case TuningObjective::kFeedbackDisturbance:
    case TuningObjective::kForwardDisturbance:
      return "m";
    case TuningObjective::kPeakCommand:
      return "v";
    case TuningObjective::kTrackingError:
      return "m2_s";
  }
  return "?";
}

namespace {

std::string FormatSeconds(double seconds) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g s", seconds);
  return buffer;
}

}  // namespace

std::string FormatDesignValues(const TuningConfig& config, const TuningOutcome& outcome) {
  std::ostringstream out;
  out << "design (" << ToString(config.design.controller()) << ", physical units):\n";
  if (outcome.design_values.empty()) out << "  (none: the optimizer returned no point)\n";
  char line[256];
  const std::vector<std::string> free = config.design.free_names();
  for (const auto& [name, value] : outcome.design_values) {
    const bool is_free = std::find(free.begin(), free.end(), name) != free.end();
    std::snprintf(line, sizeof line, "  %-20s %.8g%s\n", name.c_str(), value,
                  is_free ? "" : "   (fixed)");
    out << line;
  }
  return out.str();
}

std::string WithoutOptimizerCoordinates(const std::string& report) {
  // The optimizer works in [0, 1] coordinates of the design space; summary.txt shows the design
  // in physical units instead (result.json has both).
  std::istringstream in(report);
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  x:", 0) == 0) continue;
    out << line << "\n";
  }
  return out.str();
}

std::string FormatTuningTable(const TuningOutcome& outcome) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-28s %-14s %9s %9s %9s %9s %11s\n", "model", "status",
                "settle_s", "os_frac", "sse_mm", "peak_u_v", "fb_dist_cnt");
  out << line;
  for (std::size_t i = 0; i < outcome.evaluations.size(); ++i) {
    const DesignEvaluation& e = outcome.evaluations[i];
    const double settle = e.step.settling_time_absolute_s ? *e.step.settling_time_absolute_s : NAN;
    std::snprintf(line, sizeof line, "%-28s %-14s %9.4f %9.5f %9.4f %9.3f %11.1f\n",
                  outcome.models[i].label.c_str(), ToString(e.status), settle,
                  e.step.overshoot_fraction, 1e3 * e.step.steady_state_error,
                  e.step.peak_input, e.position_disturbance_response_counts);
    out << line;
  }
  return out.str();
}

void WriteTuningResults(const TuningConfig& config, const TuningOutcome& outcome,
                        const Provenance& provenance) {
  ResultDirectory directory(config.output_directory);
  nlohmann::json result = outcome.ToJson(config);
  std::vector<std::pair<std::string, double>> stages = outcome.stage_wall_time_s;
  if (config.nonlinear.enabled) {
    StageClock clock;
    result["nonlinear_verification"] =
        NonlinearVerificationOfTuning(config, outcome.models, outcome.evaluations);
    stages.emplace_back("nonlinear_verification", clock.Lap());
    result["stage_wall_time_s"]["nonlinear_verification"] = JsonNumber(stages.back().second);
  }
  result["provenance"] = provenance.ToJson();
  directory.Write("result.json", result.dump(2) + "\n");
  nlohmann::json controllers = nlohmann::json::array();
  for (std::size_t i = 0; i < outcome.evaluations.size(); ++i) {
    const DesignEvaluation& e = outcome.evaluations[i];
    if (e.controller.A.size() == 0 && e.controller.D.size() == 0) continue;
    nlohmann::json entry{{"model", outcome.models[i].label}, {"continuous", ToJson(e.controller)}};
    if (config.evaluation.servo_rate_hz > 0.0) {
      entry["sampled"] = ToJson(DiscretizeController(
          e.controller, config.evaluation.servo_rate_hz,
          config.evaluation.discretization == "tustin" ? ControllerDiscretization::kTustin
                                                       : ControllerDiscretization::kZeroOrderHold));
    }
    controllers.push_back(entry);
    break;  // the controller is designed on the design model: identical for every truth model
  }
  directory.Write("controller.json", controllers.dump(2) + "\n");
  directory.Write("history.csv", outcome.summary.HistoryCsv());
  std::ostringstream summary;
  summary << "status: " << ToString(outcome.status) << " — " << outcome.message << "\n"
          << "spec (" << config.problem_directory << "/spec.yaml) met on every model: "
          << (outcome.spec_met_on_all_models ? "yes" : "no") << "\n";
  if (outcome.validation) summary << "validation: " << outcome.validation->Line() << "\n";
  summary << "optimizer rows: " << outcome.constraint_rows << " constraints";
  if (config.formulation == ConstraintFormulation::kSampled) {
    summary << (outcome.constraint_window_s > 0.0
                    ? " (sampled, maxima over " + FormatSeconds(outcome.constraint_window_s) +
                          " windows)"
                    : std::string(" (sampled, one per constraint sample)"));
  }
  summary << "\nstage wall times:";
  for (const auto& [stage, seconds] : stages) {
    summary << " " << stage << " " << FormatSeconds(seconds);
  }
  summary << "\n";
  if (outcome.verification) {
    summary << "verification: " << outcome.verification->BriefReport() << "\n";
  }
  for (const TightenedLimit& t : outcome.tightened) {
    summary << "tightened by the config: " << t.key << " = " << t.config_value << " (spec: "
            << (t.spec_value ? std::to_string(*t.spec_value) : std::string("none")) << ")\n";
  }
  summary << "\n" << FormatDesignValues(config, outcome) << "\n"
          << FormatTuningTable(outcome) << "\n"
          << WithoutOptimizerCoordinates(outcome.summary.FullReport()) << "\n";
  for (const std::string& w : outcome.warnings) summary << "warning: " << w << "\n";
  directory.Write("summary.txt", summary.str());
  directory.Write("config.yaml", config.text);
  if (outcome.verification && outcome.verification->landscape) {
    directory.Write("landscape.csv", outcome.verification->LandscapeCsv());
  }
  directory.Commit();
}

}  // namespace frlq
