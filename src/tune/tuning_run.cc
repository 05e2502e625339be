#include "tune/tuning_run.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "control/controller.h"
#include "core/input_error.h"
#include "core/result_directory.h"
#include "model/problem.h"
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
  }
  return "?";
}

TuningOutcome RunTuning(const TuningConfig& config, const TuningRunOptions& run_options) {
  TuningOutcome outcome;
  const Problem problem = LoadProblem(config.problem_directory);
  const std::string design_name =
      config.design_model.empty() ? problem.default_design_model : config.design_model;
  const auto design_it = problem.design_models.find(design_name);
  if (design_it == problem.design_models.end()) {
    throw InputError(config.path, "design_model", design_name,
                     "a design model of " + problem.directory + "/design_model.yaml");
  }
  outcome.models = BuildTruthModels(config);
  for (const TruthModel& m : outcome.models) {
    for (const std::string& output :
         {config.evaluation.position_output, config.evaluation.velocity_output,
          config.evaluation.performance_output}) {
      bool found = false;
      for (const auto& name : m.plant.output_names) found = found || name == output;
      if (!found) {
        throw InputError(config.path, "evaluation", output,
                         "an output of the truth model " + problem.truth.file());
      }
    }
  }
  if (config.design.r_and_q_both_free()) {
    outcome.warnings.push_back(
        "r and q are both free, but only q/r^2 changes the optimal gain: the search is "
        "degenerate along r -> c r, q -> c^2 q");
  }

  TuningProblem tuning(config, outcome.models, design_it->second, problem.spec);
  outcome.objective_reference = tuning.objective_reference();

  OptimizerOptions options = config.optimizer;
  options.progress_callback = run_options.progress;
  std::unique_ptr<Optimizer> optimizer =
      MakeOptimizer(config.backend, options, config.nlopt, config.ipopt);
  outcome.summary = optimizer->Minimize(tuning);

  if (outcome.summary.x.size() != tuning.num_variables()) {
    outcome.status = TuningStatus::kOptimizerFailed;
    outcome.message = "the optimizer returned no point: " + outcome.summary.message;
    return outcome;
  }
  const Eigen::VectorXd design_x = tuning.DesignPart(outcome.summary.x);
  outcome.design_values = config.design.ToPhysical(design_x);
  outcome.evaluations = tuning.EvaluateInDetail(outcome.summary.x);
  bool all_met = true;
  outcome.worst_objective_metric = 0.0;
  for (const DesignEvaluation& e : outcome.evaluations) {
    all_met = all_met && e.ok();
    outcome.worst_objective_metric =
        std::max(outcome.worst_objective_metric, tuning.ObjectiveMetric(e));
  }
  // Margin constraints are part of the run's requirements too.
  const TuningConstraints& c = config.constraints;
  for (const DesignEvaluation& e : outcome.evaluations) {
    if (!e.margins) continue;
    if (c.phase_margin_deg_min && e.margins->phase_margin_deg < *c.phase_margin_deg_min) {
      all_met = false;
    }
    if (c.gain_margin_db_min && e.margins->gain_margin_db < *c.gain_margin_db_min) all_met = false;
  }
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
  } else if (all_met) {
    outcome.status = TuningStatus::kSpecMet;
    outcome.message = "spec met on all " + std::to_string(outcome.models.size()) + " truth models";
  } else {
    outcome.status = TuningStatus::kSpecNotMet;
    outcome.message = "best design violates the spec on at least one truth model";
  }
  return outcome;
}

nlohmann::json TuningOutcome::ToJson(const TuningConfig& config) const {
  using nlohmann::json;
  json design = json::object();
  for (const auto& [name, value] : design_values) design[name] = JsonNumber(value);
  if (config.design.controller() == ControllerKind::kFrlq && design_values.count("alpha_s")) {
    design["beta_s"] =
        JsonNumber(design_values.at("alpha_s") * design_values.at("beta_over_alpha"));
  }
  json evaluations_json = json::array();
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    json e = frlq::ToJson(evaluations[i]);
    e["model"] = models[i].label;
    e["carriage_offset_m"] = models[i].carriage_offset_m;
    e["parameter_sample"] = models[i].parameter_sample;
    evaluations_json.push_back(e);
  }
  // Worst case over the models of the headline metrics.
  double settling = 0.0, overshoot = 0.0, sse = 0.0, peak = 0.0, feedback = 0.0;
  bool settled = true;
  for (const DesignEvaluation& e : evaluations) {
    if (!e.evaluated()) {
      settled = false;
      continue;
    }
    if (e.step.settling_time_absolute_s) {
      settling = std::max(settling, *e.step.settling_time_absolute_s);
    } else {
      settled = false;
    }
    overshoot = std::max(overshoot, e.step.overshoot_fraction);
    sse = std::max(sse, e.step.steady_state_error);
    peak = std::max(peak, e.step.peak_input);
    feedback = std::max(feedback, e.position_disturbance_response_counts);
  }
  json warnings_json = warnings;
  return json{{"status", ToString(status)},
              {"spec_met", spec_met()},
              {"message", message},
              {"controller", ToString(config.design.controller())},
              {"objective", ToString(config.objective)},
              {"formulation", ToString(config.formulation)},
              {"objective_value", JsonNumber(worst_objective_metric)},
              {"objective_reference", JsonNumber(objective_reference)},
              {"design", design},
              {"worst_case",
               {{"settling_time_s", settled ? JsonNumber(settling) : json(nullptr)},
                {"overshoot_fraction", JsonNumber(overshoot)},
                {"steady_state_error_m", JsonNumber(sse)},
                {"peak_command", JsonNumber(peak)},
                {"feedback_disturbance_counts", JsonNumber(feedback)}}},
              {"evaluations", evaluations_json},
              {"optimizer", frlq::ToJson(summary)},
              {"warnings", warnings_json}};
}

std::string FormatTuningTable(const TuningOutcome& outcome) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-28s %-14s %9s %9s %9s %9s %11s\n", "model", "status",
                "settle_s", "os_%", "sse_mm", "peak_u", "fb_dist_cnt");
  out << line;
  for (std::size_t i = 0; i < outcome.evaluations.size(); ++i) {
    const DesignEvaluation& e = outcome.evaluations[i];
    const double settle = e.step.settling_time_absolute_s ? *e.step.settling_time_absolute_s : NAN;
    std::snprintf(line, sizeof line, "%-28s %-14s %9.4f %9.3f %9.4f %9.3f %11.1f\n",
                  outcome.models[i].label.c_str(), ToString(e.status), settle,
                  100.0 * e.step.overshoot_fraction, 1e3 * e.step.steady_state_error,
                  e.step.peak_input, e.position_disturbance_response_counts);
    out << line;
  }
  return out.str();
}

void WriteTuningResults(const TuningConfig& config, const TuningOutcome& outcome,
                        const Provenance& provenance) {
  ResultDirectory directory(config.output_directory);
  nlohmann::json result = outcome.ToJson(config);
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
  summary << "status: " << ToString(outcome.status) << " — " << outcome.message << "\n\n"
          << FormatTuningTable(outcome) << "\n"
          << outcome.summary.FullReport() << "\n";
  for (const std::string& w : outcome.warnings) summary << "warning: " << w << "\n";
  directory.Write("summary.txt", summary.str());
  directory.Write("config.yaml", config.text);
  directory.Commit();
}

}  // namespace frlq
