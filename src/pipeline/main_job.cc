#include "pipeline/main_job.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "control/design_evaluator.h"
#include "core/input_error.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "identify/identification_config.h"
#include "model/parameter_overrides.h"
#include "model/problem.h"
#include "pipeline/spec_report.h"
#include "tune/tuning_run.h"

namespace frlq {

MainJobConfig LoadMainJobConfig(const std::string& path, const std::string& problem_directory) {
  MainJobConfig config;
  config.path = path;
  config.text = ReadWholeFile(path);
  const YamlView root = YamlView::LoadString(config.text, path);
  root.CheckKeys({"output_directory", "identify", "tune", "labels", "paper_design", "description"});
  config.problem_directory = problem_directory;
  config.output_directory = root.Required("output_directory").AsString();
  config.identify_config = root.Required("identify").AsString();
  for (const YamlView& t : root.Required("tune").Elements())
    config.tune_configs.push_back(t.AsString());
  for (const YamlView& l : root.Required("labels").Elements())
    config.labels.push_back(l.AsString());
  if (config.labels.size() != config.tune_configs.size()) {
    root.Required("labels").Fail("one label per tune config (" +
                                 std::to_string(config.tune_configs.size()) + ")");
  }
  const YamlView paper = root.Required("paper_design");
  paper.CheckKeys({"alpha_s", "beta_s", "r", "q"});
  config.paper_weights = MakePaperWeights(
      paper.Required("alpha_s").AsPositiveDouble(), paper.Required("beta_s").AsPositiveDouble(),
      paper.Required("r").AsPositiveDouble(), paper.Required("q").AsPositiveDouble());
  std::string error;
  if (!config.paper_weights.IsValid(&error)) paper.Fail("valid FRLQ weights (" + error + ")");
  return config;
}

MainJobOutcome RunMainJob(const MainJobConfig& config, const std::string& command_line,
                          const std::function<void(const std::string&)>& log) {
  MainJobOutcome outcome;
  std::ostringstream summary;

  // 1. Identify the calibrated model from the shipped data.
  log("[1/4] identify: " + config.identify_config);
  const IdentificationConfig identify = LoadIdentificationConfig(config.identify_config);
  const IdentificationOutcome fit = RunIdentification(identify, command_line);
  outcome.fit_converged = fit.fit.converged();
  summary << "identify: " << (outcome.fit_converged ? "converged" : "NOT converged")
          << ", calibrated model vs data: RMS " << fit.calibrated_rms_magnitude_error_db << " dB / "
          << fit.calibrated_rms_phase_error_deg << " deg -> " << fit.result_directory << "/\n";

  // 2. Tune every design on the calibrated truth.
  std::vector<TuningConfig> tune_configs;
  std::vector<TuningOutcome> tunes;
  outcome.all_specs_met = true;
  for (std::size_t i = 0; i < config.tune_configs.size(); ++i) {
    log("[2/4] tune " + std::to_string(i + 1) + "/" + std::to_string(config.tune_configs.size()) +
        ": " + config.tune_configs[i]);
    tune_configs.push_back(LoadTuningConfig(config.tune_configs[i]));
    const TuningConfig& tc = tune_configs.back();
    tunes.push_back(RunTuning(tc));
    Provenance provenance = Provenance::Now(command_line, tc.path, tc.text);
    provenance.seeds = {tc.optimizer.seed};
    WriteTuningResults(tc, tunes.back(), provenance);
    outcome.tune_status.push_back(ToString(tunes.back().status));
    // The PD is the baseline for comparison: whether it meets the spec is reported, but the job
    // succeeds when the identification converged and every FRLQ design meets the spec.
    if (tc.design.controller() == ControllerKind::kFrlq) {
      outcome.all_specs_met = outcome.all_specs_met && tunes.back().spec_met();
    }
    summary << "tune " << config.labels[i] << ": " << ToString(tunes.back().status) << " ("
            << tunes.back().summary.num_evaluations << " evaluations, "
            << tunes.back().summary.wall_time_s << " s) -> " << tc.output_directory << "/\n";
  }

  // 3. Evaluate every design (and the paper's) in detail on the calibrated truth at the centre
  // of stroke, with the first tune config's settings.
  log("[3/4] evaluate the designs on the calibrated 13th-order model");
  const TuningConfig& reference = tune_configs.front();
  Problem problem = LoadProblem(config.problem_directory, reference.parameters_file);
  const Problem raw = LoadProblem(config.problem_directory);
  const StateSpace truth = problem.truth.AssembleStateSpace();
  const StateSpace design_model = reference.design_model.empty()
                                      ? problem.DefaultDesignModel()
                                      : problem.design_models.at(reference.design_model);
  Spec spec = problem.spec;
  spec.command_limit_v = reference.constraints.command_limit;
  EvaluationOptions options = MakeEvaluationOptions(reference, spec);
  options.compute_margins = true;
  options.record_time_series = true;
  options.record_poles = true;
  options.forward_disturbance_amplitude = 1.0;
  const DesignEvaluator evaluator(truth, design_model, spec, options);

  SpecReportInputs inputs;
  inputs.title = "frlq spec-compliance report: " + problem.truth.name();
  inputs.spec = spec;
  inputs.phase_margin_deg_min = reference.constraints.phase_margin_deg_min;
  inputs.gain_margin_db_min = reference.constraints.gain_margin_db_min;
  inputs.truth_plant = truth;
  inputs.raw_truth_plant = raw.truth.AssembleStateSpace();
  inputs.design_model = design_model;
  inputs.evaluation_options = options;
  inputs.designs.push_back({"paper design (Table 2: α 0.02, β 0.2, r 1, q 1000)",
                            evaluator.Evaluate(config.paper_weights)});
  for (std::size_t i = 0; i < tunes.size(); ++i) {
    const TuningOutcome& t = tunes[i];
    if (t.design_values.empty()) continue;
    const DesignSpace& space = tune_configs[i].design;
    DesignEvaluation e =
        space.controller() == ControllerKind::kPd
            ? evaluator.EvaluatePd(t.design_values.at("kp_per_m"), t.design_values.at("kd_per_m_s"))
            : evaluator.Evaluate(WeightsFromValues(t.design_values, space.section_kinds()));
    inputs.designs.push_back({config.labels[i], std::move(e)});
  }
  inputs.measured = ReadFrequencyData(identify.data_file, identify.data_format);
  inputs.measured_output = identify.output_name;
  const Provenance provenance = Provenance::Now(command_line, config.path, config.text);
  inputs.provenance = {{"tool", provenance.tool + " " + provenance.version},
                       {"git commit", provenance.git_commit},
                       {"build", provenance.build_type},
                       {"date (UTC)", provenance.date_utc},
                       {"command", command_line},
                       {"calibrated parameters", reference.parameters_file}};
  for (std::size_t i = 0; i < tune_configs.size(); ++i) {
    inputs.provenance.push_back(
        {"seed of " + tune_configs[i].path, std::to_string(tune_configs[i].optimizer.seed)});
  }
  inputs.configs.push_back({config.path, config.text});
  inputs.configs.push_back({identify.config_path, identify.config_text});
  for (const TuningConfig& tc : tune_configs) inputs.configs.push_back({tc.path, tc.text});
  const bool spec_ok = outcome.all_specs_met;
  inputs.summary =
      "Pipeline: identify (Ceres fit of the 13th-order model to " + identify.data_file +
      ") -> tune (" + std::to_string(tunes.size()) +
      " designs, worst case over the carriage positions) -> evaluate on the calibrated "
      "13th-order model at the centre of stroke. Overall: " +
      (spec_ok ? "every tuned FRLQ design meets the spec on every truth model."
               : "at least one tuned FRLQ design misses the spec.") +
      " The PD baseline is tuned with the same objective and constraints; the table says "
      "whether it meets them.";

  // 4. Report.
  log("[4/4] report");
  ResultDirectory directory(config.output_directory);
  const report::HtmlReport page = BuildSpecReport(inputs);
  directory.Write("report.html", page.Render());
  nlohmann::json run{{"fit_converged", outcome.fit_converged},
                     {"tune_status", outcome.tune_status},
                     {"all_specs_met", outcome.all_specs_met},
                     {"provenance", provenance.ToJson()}};
  nlohmann::json designs = nlohmann::json::array();
  for (const ReportDesign& d : inputs.designs) {
    designs.push_back(
        {{"label", d.label},
         {"status", ToString(d.evaluation.status)},
         {"settling_time_s", d.evaluation.step.settling_time_absolute_s
                                 ? nlohmann::json(*d.evaluation.step.settling_time_absolute_s)
                                 : nlohmann::json(nullptr)},
         {"overshoot_fraction", d.evaluation.step.overshoot_fraction},
         {"peak_command", d.evaluation.step.peak_input},
         {"feedback_disturbance_counts", d.evaluation.position_disturbance_response_counts}});
    summary << "  " << d.label << ": " << d.evaluation.BriefReport() << "\n";
  }
  run["designs"] = designs;
  directory.Write("run.json", run.dump(2) + "\n");
  directory.Commit();
  outcome.report_path = config.output_directory + "/report.html";
  summary << "report: " << outcome.report_path << "\n";
  outcome.summary = summary.str();
  return outcome;
}

}  // namespace frlq
