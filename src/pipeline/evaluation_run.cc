#include "pipeline/evaluation_run.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include "control/closed_loop.h"
#include "control/controller.h"
#include "control/feedback_signal_check.h"
#include "control/design_evaluation_json.h"
#include "core/input_error.h"
#include "core/input_file.h"
#include "core/result_directory.h"
#include "linear/simulation.h"
#include "model/modes.h"
#include "model/problem.h"
#include "pipeline/nonlinear_evaluation_result.h"
#include "tune/tuning_problem.h"

namespace frlq {

const char* ToString(EvaluationRunStatus status) {
  return status == EvaluationRunStatus::kCompleted ? "completed" : "evaluation_failed";
}

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

bool Failed(const DesignEvaluation& e) {
  return e.status == EvaluationStatus::kSynthesisFailed || e.status == EvaluationStatus::kUnstable;
}

FrlqWeights WeightsOf(const EvaluationDesign& d) {
  return MakeFirstOrderWeights(d.alpha_s, d.beta_s, d.r, d.q);
}

// The PD baseline on one model: the fixed gains, or the searched ones (tune/pd_search.h: the
// gains with overshoot <= the allowed fraction whose settling time is closest to the target).
// The search uses a fast evaluator (no margins, series or poles: the criterion needs the step
// metrics only); the chosen gains are then evaluated in full.
DesignEvaluation BaselinePd(const StateSpace& plant, const StateSpace& design, const Spec& spec,
                            const EvaluationOptions& options, const PdBaseline& pd,
                            std::optional<PdSearchResult>& search_record) {
  if (pd.fixed()) {
    const DesignEvaluator evaluator(plant, design, spec, options);
    return evaluator.EvaluatePd(*pd.kp_per_m, *pd.kd_per_m_s);
  }
  EvaluationOptions fast = options;
  fast.compute_margins = false;
  fast.record_time_series = false;
  fast.record_poles = false;
  Spec search_spec = spec;  // margins are judged on the chosen gains, not during the search
  search_spec.phase_margin_deg_min.reset();
  search_spec.gain_margin_db_min.reset();
  const DesignEvaluator search(plant, design, search_spec, fast);
  PdSearchOptions search_options;
  search_options.method = pd.method;
  search_options.kp_min = pd.kp_grid.min;
  search_options.kp_max = pd.kp_grid.max;
  search_options.kd_min = pd.kd_grid.min;
  search_options.kd_max = pd.kd_grid.max;
  search_options.kp_count = pd.kp_grid.count;
  search_options.kd_count = pd.kd_grid.count;
  search_options.target_settling_s = pd.target_settling_s;
  search_options.max_overshoot_fraction = pd.max_overshoot_fraction;
  search_record = SearchPdGains(search, search_options);
  const PdSearchResult& result = *search_record;
  const DesignEvaluator evaluator(plant, design, spec, options);
  if (!result.found) {
    // Nothing qualifies: report the bounds' first point, marked in the message.
    DesignEvaluation e = evaluator.EvaluatePd(pd.kp_grid.min, pd.kd_grid.min);
    e.message = std::string("no PD gains in the search ") +
                (pd.method == PdSearchMethod::kGrid ? "grid" : "bounds") +
                " settle with overshoot <= " + std::to_string(pd.max_overshoot_fraction) + "; " +
                e.message;
    return e;
  }
  return evaluator.EvaluatePd(result.kp_per_m, result.kd_per_m_s);
}

std::optional<PaperGains> FilterFormGains(const StateSpace& design, const EvaluationDesign& d) {
  if (design.num_states() != 2) return std::nullopt;
  const FrlqSynthesis synthesis = SynthesizeFrlq(design, WeightsOf(d));
  if (!synthesis.ok()) return std::nullopt;
  return PaperTable2Gains(synthesis);
}

std::string Number(double value, int digits) {
  if (!std::isfinite(value)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

double OrNan(const std::optional<double>& value) { return value ? *value : kNan; }

}  // namespace

EvaluationOutcome RunEvaluation(const EvaluationConfig& config,
                                const std::vector<EvaluationDesign>& table_designs,
                                const EvaluationRunOptions& run_options) {
  EvaluationOutcome outcome;
  const Problem problem = LoadProblem(config.problem_directory);
  const std::string design_key =
      config.design_model.empty() ? problem.default_design_model : config.design_model;
  if (!problem.design_models.count(design_key)) {
    throw InputError(config.path, "design_model", design_key,
                     "a model of " + problem.directory + "/design_model.yaml");
  }
  const StateSpace& design = problem.design_models.at(design_key);
  const Spec& spec = problem.spec;
  outcome.counts_per_metre = spec.counts_per_metre;
  outcome.design_model_name = design_key;

  outcome.models.push_back({"design_model",
                            "design model '" + design_key + "' with position and velocity outputs",
                            MakeMeasuredDesignPlant(design)});
  outcome.models.push_back({"truth", problem.truth.file() + ", nominal parameters",
                            problem.truth.AssembleStateSpace()});
  if (!config.parameters_file.empty()) {
    const Problem calibrated = LoadProblem(config.problem_directory, config.parameters_file);
    outcome.models.push_back({"truth_calibrated",
                              problem.truth.file() + " with " + config.parameters_file,
                              calibrated.truth.AssembleStateSpace()});
  }

  // The same options every command builds (tune, run): same design, same model, same verdict.
  const EvaluationOptions options = MakeDetailedEvaluationOptions(config.evaluation, spec);
  // Every named feedback signal must be an output of every model judged: a wrong name is the
  // user's input (exit 2, naming the key), found before any computation.
  for (const EvaluatedModel& m : outcome.models) {
    if (const auto unknown = FindUnknownFeedbackSignal(options.signals, m.plant)) {
      throw InputError(config.path, "evaluation." + unknown->key, unknown->name,
                       "an output of the " + m.name + " model (" + m.description + "): one of " +
                           unknown->known_names + " (the default names are " +
                           problem.directory + "/spec.yaml's signals)");
    }
  }
  bool any_failure = false;
  outcome.spec_met = true;
  EvaluationProgress progress;
  progress.total = static_cast<int>(outcome.models.size() *
                                    (1 + config.designs.size() + table_designs.size()));
  const auto report = [&](const char* stage, const std::string& model, const std::string& name) {
    if (!run_options.progress) return;
    progress.stage = stage;
    progress.model = model;
    progress.design = name;
    run_options.progress(progress);
  };
  for (EvaluatedModel& m : outcome.models) {
    const Eigen::Index position = m.plant.OutputIndex(options.signals.position_output);
    m.velocity_constant_m_s_per_v = ComputeLowFrequencyGain(m.plant, position).velocity_constant;
    EvaluatedDesign pd;
    pd.name = "pd";
    report("PD baseline", m.name, pd.name);
    pd.evaluation = BaselinePd(m.plant, design, spec, options, config.pd, pd.pd_search);
    ++progress.done;
    m.designs.push_back(std::move(pd));
    const DesignEvaluator evaluator(m.plant, design, spec, options);
    for (const EvaluationDesign& d : config.designs) {
      EvaluatedDesign e;
      e.name = d.name;
      e.values = d;
      report("design", m.name, d.name);
      e.evaluation = evaluator.Evaluate(WeightsOf(d));
      ++progress.done;
      e.filter_form_gains = FilterFormGains(design, d);
      m.designs.push_back(std::move(e));
    }
    for (const EvaluatedDesign& e : m.designs) {
      any_failure = any_failure || Failed(e.evaluation);
      outcome.spec_met = outcome.spec_met && e.evaluation.ok();
    }
    if (!table_designs.empty()) {
      EvaluationOptions fast = options;
      fast.record_time_series = false;
      fast.record_poles = false;
      const DesignEvaluator table_evaluator(m.plant, design, spec, fast);
      std::vector<DesignEvaluation> rows;
      for (const EvaluationDesign& d : table_designs) {
        report("designs CSV", m.name, d.name);
        rows.push_back(table_evaluator.Evaluate(WeightsOf(d)));
        ++progress.done;
        any_failure = any_failure || Failed(rows.back());
      }
      outcome.table_designs.push_back({m.name, std::move(rows)});
    }
  }
  outcome.table_design_values = table_designs;

  // Step plus the feedback disturbance test on the truth model, simulated on the loop: the
  // time-domain view of the steady-state amplitude in the metrics.
  const DisturbanceTest* feedback = spec.FindDisturbance(DisturbanceInjection::kPositionMeasurement);
  if (feedback) {
    const EvaluatedModel& truth = outcome.models[1];
    report("disturbance simulation", truth.name, "");
    const double T = 1.0 / options.servo_rate_hz;
    const Eigen::Index N =
        static_cast<Eigen::Index>(std::llround(config.disturbance_simulation_s / T)) + 1;
    outcome.disturbance_time_s = Eigen::VectorXd::LinSpaced(N, 0.0, static_cast<double>(N - 1) * T);
    for (const EvaluatedDesign& d : truth.designs) {
      if (!d.evaluation.evaluated()) continue;
      const StateSpace controller =
          options.implementation == ControllerImplementation::kSampledData
              ? DiscretizeController(d.evaluation.controller, options.servo_rate_hz,
                                     options.discretization)
              : d.evaluation.controller;
      const ClosedLoop loop = CloseLoop(truth.plant, controller, options.signals);
      Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(loop.system.num_inputs(), N);
      inputs.row(ClosedLoopPorts::kReference).setConstant(spec.travel_m);
      inputs.row(ClosedLoopPorts::kPositionDisturbance) =
          SinusoidSamples(spec.AmplitudeInSignalUnits(*feedback), feedback->frequency_rad_s, 0.0,
                          T, N)
              .transpose();
      const SimulationResult sim = SimulateInputSequence(loop.system, inputs, T);
      outcome.disturbance_position_counts.push_back(
          {d.name, sim.outputs.row(ClosedLoopPorts::kPosition).transpose() * spec.counts_per_metre});
    }
  }

  outcome.status =
      any_failure ? EvaluationRunStatus::kEvaluationFailed : EvaluationRunStatus::kCompleted;
  outcome.message = any_failure ? "a synthesis failed or a loop is unstable on some model"
                    : outcome.spec_met ? "every design meets the spec on every model"
                                       : "at least one design misses the spec on some model";
  return outcome;
}

nlohmann::json EvaluationOutcome::ToJson(const EvaluationConfig& config) const {
  using nlohmann::json;
  json models_json = json::object();
  for (const EvaluatedModel& m : models) {
    const DesignEvaluation& baseline = m.designs.front().evaluation;
    json designs_json = json::object();
    for (const EvaluatedDesign& d : m.designs) {
      json entry{{"kind", d.name == "pd" ? "pd" : "frlq"}, {"evaluation", frlq::ToJson(d.evaluation)}};
      if (d.name != "pd") {
        entry["values"] = {{"alpha_s", d.values.alpha_s},
                           {"beta_s", d.values.beta_s},
                           {"r", d.values.r},
                           {"q", d.values.q}};
      } else {
        entry["values"] = {{"kp_per_m", JsonNumber(d.evaluation.pd.kp_per_m)},
                           {"kd_per_m_s", JsonNumber(d.evaluation.pd.kd_per_m_s)}};
        if (d.pd_search) {
          const PdSearchResult& r = *d.pd_search;
          entry["search"] = {{"method", ToString(r.method)},
                             {"termination", ToString(r.termination)},
                             {"message", r.message},
                             {"found", r.found},
                             {"kp_per_m", JsonNumber(r.kp_per_m)},
                             {"kd_per_m_s", JsonNumber(r.kd_per_m_s)},
                             {"settling_time_s", JsonNumber(r.settling_time_s)},
                             {"distance_to_target_s", JsonNumber(r.distance_s)},
                             {"evaluations", r.evaluations},
                             {"starts", r.num_starts},
                             {"converged_starts", r.num_converged_starts},
                             {"start_spread_log10", JsonNumber(r.start_spread_log10)}};
        }
      }
      if (d.filter_form_gains) {
        const PaperGains& g = *d.filter_form_gains;
        entry["filter_form_gains"] = {{"Kz", g.Kz}, {"Kx", g.Kx}, {"Kv", g.Kv},
                                      {"Uz", g.Uz}, {"Ux", g.Ux}, {"Uv", g.Uv}};
      }
      entry["feedback_disturbance_ratio_to_pd"] =
          JsonNumber(d.evaluation.position_disturbance_response_m /
                     baseline.position_disturbance_response_m);
      entry["forward_disturbance_ratio_to_pd"] = JsonNumber(
          d.evaluation.forward_disturbance_response_m / baseline.forward_disturbance_response_m);
      designs_json[d.name] = entry;
    }
    models_json[m.name] = {{"description", m.description},
                           {"velocity_constant_m_s_per_v", JsonNumber(m.velocity_constant_m_s_per_v)},
                           {"designs", designs_json}};
  }
  json simulated = json::object();
  for (const auto& [name, counts] : disturbance_position_counts) {
    // Steady-state amplitude of the simulated position over the last 2 s (half peak-to-peak).
    const Eigen::Index n = counts.size();
    const double t_end = disturbance_time_s[n - 1];
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (disturbance_time_s[k] < t_end - 2.0) continue;
      lo = std::min(lo, counts[k]);
      hi = std::max(hi, counts[k]);
    }
    simulated[name] = {{"simulated_amplitude_counts", JsonNumber(0.5 * (hi - lo))}};
  }
  return json{{"schema", "frlq.evaluation_result"},
              {"schema_version", kEvaluationResultSchemaVersion},
              {"status", ToString(status)},
              {"spec_met", spec_met},
              {"message", message},
              {"problem", config.problem_directory},
              {"design_model", design_model_name},
              {"counts_per_metre", counts_per_metre},
              {"models", models_json},
              {"disturbance_simulation_truth", simulated}};
}

std::string EvaluationOutcome::MetricsCsv() const {
  std::ostringstream csv;
  csv << std::setprecision(8);
  csv << "model,design,controller,alpha_s,beta_s,r,q,kp_per_m,kd_per_m_s,status,stability,"
         "spec_met,settling_time_s,overshoot_fraction,steady_state_error_m,rise_time_s,"
         "peak_command_v,feedback_disturbance_counts,forward_disturbance_counts,"
         "gain_margin_db,phase_margin_deg,gain_crossover_rad_s,disk_margin,peak_sensitivity\n";
  const auto row = [&csv](const std::string& model, const std::string& name,
                          const EvaluationDesign* values, const DesignEvaluation& e) {
    const auto num = [&csv](double v) {
      if (std::isfinite(v)) csv << v;
      csv << ",";
    };
    const bool pd = e.controller_kind == "pd";
    const bool ok = e.evaluated();
    csv << model << "," << name << "," << e.controller_kind << ",";
    num(values ? values->alpha_s : kNan);
    num(values ? values->beta_s : kNan);
    num(values ? values->r : kNan);
    num(values ? values->q : kNan);
    num(pd ? e.pd.kp_per_m : kNan);
    num(pd ? e.pd.kd_per_m_s : kNan);
    csv << ToString(e.status) << "," << ToString(e.stability) << ","
        << (e.ok() ? "true" : "false") << ",";
    num(ok ? OrNan(e.step.settling_time_absolute_s) : kNan);
    num(ok ? e.step.overshoot_fraction : kNan);
    num(ok ? e.step.steady_state_error : kNan);
    num(ok ? OrNan(e.step.rise_time_s) : kNan);
    num(ok ? e.step.peak_input : kNan);
    num(ok ? e.position_disturbance_response_counts : kNan);
    num(ok ? e.forward_disturbance_response_counts : kNan);
    num(e.margins ? e.margins->gain_margin_db : kNan);
    num(e.margins ? e.margins->phase_margin_deg : kNan);
    num(e.margins ? e.margins->gain_crossover_rad_s : kNan);
    num(e.margins ? e.margins->disk_margin : kNan);
    if (e.margins && std::isfinite(e.margins->peak_sensitivity)) csv << e.margins->peak_sensitivity;
    csv << "\n";
  };
  for (const EvaluatedModel& m : models) {
    for (const EvaluatedDesign& d : m.designs) {
      row(m.name, d.name, d.name == "pd" ? nullptr : &d.values, d.evaluation);
    }
  }
  for (const auto& [model, rows] : table_designs) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      row(model, table_design_values[i].name, &table_design_values[i], rows[i]);
    }
  }
  return csv.str();
}

std::string FillTemplate(const std::string& text, const nlohmann::json& data,
                         const std::string& template_label) {
  std::string out;
  std::size_t pos = 0;
  int line = 1;
  while (true) {
    const std::size_t open = text.find("{{", pos);
    if (open == std::string::npos) {
      out.append(text, pos, std::string::npos);
      return out;
    }
    out.append(text, pos, open - pos);
    for (std::size_t i = pos; i < open; ++i) line += text[i] == '\n' ? 1 : 0;
    const std::size_t close = text.find("}}", open);
    if (close == std::string::npos) {
      throw InputError(template_label, "line " + std::to_string(line), text.substr(open, 40),
                       "a placeholder closed by }}", line);
    }
    const std::string inner = text.substr(open + 2, close - open - 2);
    const std::size_t bar = inner.find('|');
    const std::string pointer = inner.substr(0, bar);
    int digits = 4;
    if (bar != std::string::npos) {
      try {
        digits = std::stoi(inner.substr(bar + 1));
      } catch (const std::exception&) {
        digits = -1;
      }
      if (digits < 1 || digits > 17) {
        throw InputError(template_label, "line " + std::to_string(line), inner,
                         "{{/pointer|digits}} with 1 <= digits <= 17", line);
      }
    }
    nlohmann::json::json_pointer ptr;
    try {
      ptr = nlohmann::json::json_pointer(pointer);
    } catch (const std::exception&) {
      throw InputError(template_label, "line " + std::to_string(line), pointer,
                       "a JSON pointer such as /models/truth/designs/pd/evaluation/spec_met", line);
    }
    if (!data.contains(ptr)) {
      throw InputError(template_label, "line " + std::to_string(line), pointer,
                       "a JSON pointer into result.json", line);
    }
    const nlohmann::json& value = data.at(ptr);
    if (value.is_number()) {
      out += Number(value.get<double>(), digits);
    } else if (value.is_string()) {
      out += value.get<std::string>();
    } else if (value.is_boolean()) {
      out += value.get<bool>() ? "true" : "false";
    } else if (value.is_null()) {
      out += "n/a";
    } else {
      out += value.dump();
    }
    pos = close + 2;
  }
}

void WriteEvaluationResults(const EvaluationConfig& config, const EvaluationOutcome& outcome,
                            const Provenance& provenance) {
  nlohmann::json result = outcome.ToJson(config);
  std::string note;
  if (!config.note_template.empty()) {
    note = FillTemplate(ReadInputFile(config.note_template, InputFileKind::kConfig), result,
                        config.note_template);
  }
  if (config.nonlinear.enabled) {
    result["nonlinear_verification"] = NonlinearVerificationOfEvaluation(config, outcome);
  }
  result["provenance"] = provenance.ToJson();

  std::ostringstream series;
  series << std::setprecision(8) << "time_s";
  std::vector<const Eigen::VectorXd*> columns;
  Eigen::Index rows = 0;
  for (const EvaluatedModel& m : outcome.models) {
    for (const EvaluatedDesign& d : m.designs) {
      if (!d.evaluation.evaluated() || d.evaluation.time_s.size() == 0) continue;
      series << "," << m.name << "_" << d.name << "_position_m," << m.name << "_" << d.name
             << "_command_v";
      columns.push_back(&d.evaluation.position_m);
      columns.push_back(&d.evaluation.command);
      rows = std::max(rows, d.evaluation.time_s.size());
    }
  }
  series << "\n";
  const Eigen::VectorXd* time = nullptr;
  for (const EvaluatedModel& m : outcome.models) {
    for (const EvaluatedDesign& d : m.designs) {
      if (d.evaluation.time_s.size() == rows && rows > 0) time = &d.evaluation.time_s;
    }
  }
  for (Eigen::Index k = 0; k < rows && time; ++k) {
    series << (*time)[k];
    for (const auto* c : columns) {
      series << ",";
      if (k < c->size()) series << (*c)[k];
    }
    series << "\n";
  }

  std::ostringstream disturbance;
  disturbance << std::setprecision(8) << "time_s";
  for (const auto& [name, v] : outcome.disturbance_position_counts) {
    disturbance << "," << name << "_position_counts";
  }
  disturbance << "\n";
  for (Eigen::Index k = 0; k < outcome.disturbance_time_s.size(); ++k) {
    disturbance << outcome.disturbance_time_s[k];
    for (const auto& [name, v] : outcome.disturbance_position_counts) disturbance << "," << v[k];
    disturbance << "\n";
  }

  ResultDirectory out(config.output_directory);
  out.Write("result.json", result.dump(2) + "\n");
  out.Write("controller.json", EvaluationControllersJson(config, outcome).dump(2) + "\n");
  out.Write("metrics.csv", outcome.MetricsCsv());
  out.Write("step_responses.csv", series.str());
  if (!outcome.disturbance_position_counts.empty()) {
    out.Write("disturbance_response.csv", disturbance.str());
  }
  if (!note.empty()) out.Write("NOTE.md", note);
  out.Write("provenance.json", provenance.ToJson().dump(2) + "\n");
  out.Write("config.yaml", config.text);
  out.Commit();
}

}  // namespace frlq
