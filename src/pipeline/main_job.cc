#include "pipeline/main_job.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "control/design_evaluation_json.h"
#include "control/design_evaluator.h"
#include "core/deprecated_key.h"
#include "core/input_error.h"
#include "core/input_file.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "identify/identification_config.h"
#include "model/parameter_overrides.h"
#include "model/problem.h"
#include "pipeline/result_report.h"
#include "pipeline/spec_report.h"
#include "tune/tuning_problem.h"
#include "tune/tuning_run.h"

namespace frlq {

MainJobConfig LoadMainJobConfig(const std::string& path, const std::string& problem_directory) {
  MainJobConfig config;
  config.path = path;
  config.text = ReadInputFile(path, InputFileKind::kConfig);
  const YamlView root = YamlView::LoadString(config.text, path);
  root.CheckKeys({"output_directory", "identify", "identify_acceptance", "tune", "labels",
                  "reference_designs", "paper_design", "description"});
  // Free text for the reader; still text, not a structure that was meant as a key.
  if (auto description = root.Optional("description")) (void)description->AsString();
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
  const auto read_weights = [](const YamlView& node) {
    FrlqWeights weights = MakeFirstOrderWeights(
        node.Required("alpha_s").AsPositiveDouble(), node.Required("beta_s").AsPositiveDouble(),
        node.Required("r").AsPositiveDouble(), node.Required("q").AsPositiveDouble());
    std::string error;
    if (!weights.IsValid(&error)) node.Fail("valid FRLQ weights (" + error + ")");
    return weights;
  };
  if (auto designs = root.Optional("reference_designs")) {
    for (const YamlView& d : designs->Elements()) {
      d.CheckKeys({"label", "alpha_s", "beta_s", "r", "q"});
      config.reference_designs.push_back({d.Required("label").AsString(), read_weights(d)});
    }
  }
  if (auto paper = root.Optional("paper_design")) {
    WarnDeprecatedKey(path, "paper_design", "reference_designs (a list with labels)");
    paper->CheckKeys({"alpha_s", "beta_s", "r", "q"});
    config.reference_designs.push_back({"reference design", read_weights(*paper)});
  }
  if (auto acceptance = root.Optional("identify_acceptance")) {
    acceptance->CheckKeys({"rms_magnitude_error_db_max", "rms_phase_error_deg_max"});
    config.rms_magnitude_error_db_max = acceptance->GetPositiveDouble(
        "rms_magnitude_error_db_max", config.rms_magnitude_error_db_max);
    config.rms_phase_error_deg_max =
        acceptance->GetPositiveDouble("rms_phase_error_deg_max", config.rms_phase_error_deg_max);
  }
  return config;
}

const char* ToString(MainJobStatus status) {
  return status == MainJobStatus::kCompleted ? "completed" : "identification_failed";
}

namespace {

std::filesystem::path Canonical(const std::string& path) {
  return std::filesystem::weakly_canonical(std::filesystem::absolute(path));
}

// The chain identify -> tune -> report holds only when every step works on the problem `frlq
// run` was given and the tune steps read what the identify step writes. Throws InputError
// naming the tune config's key.
void CheckChain(const MainJobConfig& config, const IdentificationConfig& identify,
                const std::vector<TuningConfig>& tune_configs) {
  const std::filesystem::path problem = Canonical(config.problem_directory);
  const std::filesystem::path calibrated =
      Canonical((std::filesystem::path(identify.output_directory) / "calibrated_parameters.yaml")
                    .string());
  if (Canonical(identify.problem_directory) != problem) {
    throw InputError(identify.config_path, "problem", identify.problem_directory,
                     "the problem frlq run was given (" + config.problem_directory + ")");
  }
  for (const TuningConfig& tc : tune_configs) {
    if (Canonical(tc.problem_directory) != problem) {
      throw InputError(tc.path, "problem", tc.problem_directory,
                       "the problem frlq run was given (" + config.problem_directory + ")");
    }
    if (tc.parameters_file.empty() || Canonical(tc.parameters_file) != calibrated) {
      throw InputError(tc.path, "parameters_file", tc.parameters_file,
                       "the calibrated parameters the identify step writes (" +
                           calibrated.string() + ", from " + identify.config_path + ")");
    }
  }
}


// The locks of every output of the job, held for the whole run.
struct MainJobReservations {
  std::vector<OutputLock> locks;
};

// Checks what the steps will read (the problem, the data, each tune config's truth models) and
// reserves every output folder, so that bad input fails before the first computation. Throws
// InputError.
MainJobReservations ReserveMainJobOutputs(const MainJobConfig& config,
                                          const IdentificationConfig& identify,
                                          const std::vector<TuningConfig>& tune_configs) {
  (void)LoadProblem(config.problem_directory);
  (void)ReadFrequencyData(identify.data_file, identify.data_format);
  const std::filesystem::path identify_output =
      std::filesystem::absolute(identify.output_directory).lexically_normal();
  for (const TuningConfig& tc : tune_configs) {
    // A parameters file the identify step writes does not exist yet (or is the previous run's):
    // check the models without it.
    TuningConfig check = tc;
    const std::filesystem::path parameters =
        std::filesystem::absolute(tc.parameters_file).lexically_normal();
    const std::string relative = parameters.lexically_relative(identify_output).string();
    if (!tc.parameters_file.empty() && !relative.empty() && relative.rfind("..", 0) != 0) {
      check.parameters_file.clear();
    }
    (void)BuildTruthModels(check);
  }

  std::vector<std::pair<std::string, OutputSource>> outputs;
  outputs.push_back({identify.output_directory, {identify.config_path, "output_directory"}});
  for (const TuningConfig& tc : tune_configs) {
    outputs.push_back({tc.output_directory, {tc.path, "output_directory"}});
  }
  outputs.push_back({config.output_directory, {config.path, "output_directory"}});
  MainJobReservations reservations;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [path, source] = outputs[i];
    for (std::size_t j = 0; j < i; ++j) {
      if (std::filesystem::absolute(path).lexically_normal() ==
          std::filesystem::absolute(outputs[j].first).lexically_normal()) {
        throw InputError(source.file, source.key, path,
                         "an output folder of its own, but " + outputs[j].second.file +
                             " writes there too");
      }
    }
    reservations.locks.push_back(ReserveResultFolder(path, source));
  }
  return reservations;
}

}  // namespace

DesignEvaluator MakeRunEvaluator(const StateSpace& truth, const StateSpace& design_model,
                                 const Spec& spec, const EvaluationSettings& settings) {
  return DesignEvaluator(truth, design_model, spec, MakeDetailedEvaluationOptions(settings, spec));
}

MainJobOutcome RunMainJob(const MainJobConfig& config, const std::string& command_line,
                          const std::function<void(const std::string&)>& log) {
  MainJobProgress progress;
  progress.stage = log;
  return RunMainJob(config, command_line, progress);
}

MainJobOutcome RunMainJob(const MainJobConfig& config, const std::string& command_line,
                          const MainJobProgress& progress) {
  const auto log = [&progress](const std::string& line) {
    if (progress.stage) progress.stage(line);
  };
  MainJobOutcome outcome;
  std::ostringstream summary;

  // 0. All or nothing: every config, the problem and the data are loaded and checked, and every
  // output is reserved (checked and locked), before the first computation; the results are staged
  // and swapped in together at the end, so a failure at any step leaves every earlier result
  // as it was.
  IdentificationConfig identify = LoadIdentificationConfig(config.identify_config);
  identify.fit.progress = progress.fit;
  std::vector<TuningConfig> tune_configs;
  for (const std::string& path : config.tune_configs) tune_configs.push_back(LoadTuningConfig(path));
  CheckChain(config, identify, tune_configs);
  const MainJobReservations reservations = ReserveMainJobOutputs(config, identify, tune_configs);
  ResultTransaction transaction;
  // Tune configs read the calibrated parameters identify writes: from its staged folder.
  auto staged = [&transaction](const std::string& path) {
    return path.empty() ? path : transaction.Resolve(path).string();
  };

  // 1. Identify the calibrated model from the shipped data.
  log("[1/4] identify: " + config.identify_config);
  const IdentificationOutcome fit = RunIdentification(identify, command_line);
  outcome.fit_converged = fit.fit.converged();
  summary << "identify: " << (outcome.fit_converged ? "converged" : "NOT converged")
          << ", calibrated model vs data: RMS " << fit.calibrated_rms_magnitude_error_db << " dB / "
          << fit.calibrated_rms_phase_error_deg << " deg -> " << fit.result_directory << "/\n";
  // A fit that did not converge, or converged to a model that does not match the data, is no
  // basis for tuning: stop here with a clear status (nothing of this run is written).
  const bool adequate =
      fit.calibrated_rms_magnitude_error_db <= config.rms_magnitude_error_db_max &&
      fit.calibrated_rms_phase_error_deg <= config.rms_phase_error_deg_max;
  if (!outcome.fit_converged || !adequate) {
    outcome.status = MainJobStatus::kIdentificationFailed;
    outcome.all_specs_met = false;
    outcome.message =
        !outcome.fit_converged
            ? "identification did not converge (" + identify.config_path + "): no tuning"
            : "identification inadequate: calibrated model vs data RMS " +
                  std::to_string(fit.calibrated_rms_magnitude_error_db) + " dB / " +
                  std::to_string(fit.calibrated_rms_phase_error_deg) + " deg exceeds " +
                  std::to_string(config.rms_magnitude_error_db_max) + " dB / " +
                  std::to_string(config.rms_phase_error_deg_max) +
                  " deg (identify_acceptance): no tuning";
    summary << "frlq run: " << ToString(outcome.status) << ": " << outcome.message << "\n";
    outcome.summary = summary.str();
    return outcome;
  }

  // 2. Tune every design on the calibrated truth.
  std::vector<TuningOutcome> tunes;
  outcome.all_specs_met = true;
  for (std::size_t i = 0; i < config.tune_configs.size(); ++i) {
    log("[2/4] tune " + std::to_string(i + 1) + "/" + std::to_string(config.tune_configs.size()) +
        ": " + config.tune_configs[i]);
    const TuningConfig& tc = tune_configs[i];
    TuningConfig staged_tc = tc;
    staged_tc.parameters_file = staged(tc.parameters_file);
    TuningRunOptions tune_options;
    tune_options.progress = progress.tune;
    tunes.push_back(RunTuning(staged_tc, tune_options));
    Provenance provenance = Provenance::Now(command_line, tc.path, tc.text);
    provenance.seeds = {tc.optimizer.seed};
    // The staged config: the nonlinear verification in WriteTuningResults loads the calibrated
    // parameters again, which must be this run's (staged), not the previous run's.
    WriteTuningResults(staged_tc, tunes.back(), provenance);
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
  log("[3/4] evaluate the designs on the calibrated truth model");
  const TuningConfig& reference = tune_configs.front();
  Problem problem = LoadProblem(config.problem_directory, staged(reference.parameters_file));
  const Problem raw = LoadProblem(config.problem_directory);
  const StateSpace truth = problem.truth.AssembleStateSpace();
  const StateSpace design_model = reference.design_model.empty()
                                      ? problem.DefaultDesignModel()
                                      : problem.design_models.at(reference.design_model);
  // The problem's spec and the options every command uses: the verdicts here are those of
  // `frlq evaluate` and `frlq tune` for the same design on the same model.
  const Spec& spec = problem.spec;
  const DesignEvaluator evaluator = MakeRunEvaluator(truth, design_model, spec, reference.evaluation);
  const EvaluationOptions& options = evaluator.options();

  SpecReportInputs inputs;
  inputs.title = "frlq spec-compliance report: " + problem.truth.name();
  inputs.spec = spec;
  inputs.phase_margin_deg_min = spec.phase_margin_deg_min;
  inputs.gain_margin_db_min = spec.gain_margin_db_min;
  inputs.truth_plant = truth;
  inputs.raw_truth_plant = raw.truth.AssembleStateSpace();
  inputs.design_model = design_model;
  inputs.evaluation_options = options;
  for (const auto& [label, weights] : config.reference_designs) {
    inputs.designs.push_back({label, evaluator.Evaluate(weights)});
  }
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
      "Pipeline: identify (Ceres fit of the truth model to " + identify.data_file +
      ") -> tune (" + std::to_string(tunes.size()) +
      " designs, worst case over each config's truth-model set) -> evaluate on the calibrated "
      "model with its nominal parameters, against " +
      config.problem_directory + "/spec.yaml. Overall: " +
      (spec_ok ? "every tuned FRLQ design meets the spec on every truth model."
               : "at least one tuned FRLQ design misses the spec.") +
      " The PD baseline is tuned with the same objective and constraints; the table says "
      "whether it meets them.";

  // 4. Report.
  log("[4/4] report");
  ResultDirectory directory(config.output_directory);
  // The identification fit and the tune steps' nonlinear verification, read from the steps'
  // result folders (staged, not yet swapped in) as `frlq report` reads them.
  std::vector<ResultFolder> step_folders;
  std::vector<std::string> step_paths = {identify.output_directory};
  for (const TuningConfig& tc : tune_configs) step_paths.push_back(tc.output_directory);
  for (const std::string& path : step_paths) {
    step_folders.push_back(ReadResultFolder(transaction.Resolve(path)));
    step_folders.back().display_path = path;
  }
  inputs.add_sections = [&step_folders](report::HtmlReport& page) {
    for (const ResultFolder& folder : step_folders) AddFitAndNonlinearSections(page, folder);
  };
  const report::HtmlReport page = BuildSpecReport(inputs);
  directory.Write("report.html", page.Render());
  nlohmann::json run{{"schema", "frlq.run_result"},
                     {"schema_version", kRunResultSchemaVersion},
                     {"status", ToString(outcome.status)},
                     {"problem", config.problem_directory},
                     {"fit_converged", outcome.fit_converged},
                     {"tune_status", outcome.tune_status},
                     {"all_specs_met", outcome.all_specs_met},
                     {"provenance", provenance.ToJson()}};
  nlohmann::json designs = nlohmann::json::array();
  for (const ReportDesign& d : inputs.designs) {
    nlohmann::json entry = ToJson(d.evaluation);
    entry["label"] = d.label;
    designs.push_back(entry);
    summary << "  " << d.label << ": " << d.evaluation.BriefReport() << "\n";
  }
  run["designs"] = designs;
  directory.Write("run.json", run.dump(2) + "\n");
  directory.Commit();
  transaction.Commit();  // every step's result folder swapped in
  outcome.report_path = config.output_directory + "/report.html";
  summary << "report: " << outcome.report_path << "\n";
  outcome.summary = summary.str();
  return outcome;
}

}  // namespace frlq
