// The export pipeline. Decisions:
// - The controller is taken from controller.json exactly as the run wrote it (sampled form at
//   the servo rate); the analysis re-derives nothing but the back-calculation gain, from the
//   continuous form and the same discretization.
// - The closed-loop analysis needs the plant, which result folders do not store: it is rebuilt
//   from the run's config.yaml (problem, parameters, truth-model set) with the same builders the
//   run used. When that fails (a folder moved away from its problem) the code is still written
//   and export.json says why the analysis was skipped.
// - Fixed-point binary points come from the controller states' peaks in the linear step and the
//   saturated nonlinear steps on the first truth model, times 8 (3 bits of headroom), so the
//   fixed-point states cannot overflow on the runs they were sized for; without a plant, from
//   an l1 bound of the state impulse response for unit inputs.
#include "export/export_run.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "control/design_evaluation_json.h"
#include "control/nonlinear_simulation.h"
#include "control/problem_settings.h"
#include "core/input_error.h"
#include "core/input_file.h"
#include "core/result_directory.h"
#include "export/design_files.h"
#include "export/quantization_analysis.h"
#include "model/problem.h"
#include "model/spec.h"
#include "pipeline/evaluation_config.h"
#include "tune/result_json.h"
#include "tune/tuning_config.h"
#include "tune/nonlinear_verification.h"
#include "tune/tuning_problem.h"

namespace frlq {

namespace {

const std::set<std::string> kFormats = {"c", "coefficients", "octave", "python"};

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j, const std::string& file,
                               const std::string& key, Eigen::Index rows_hint) {
  if (!j.is_array()) throw InputError(file, key, j.dump().substr(0, 60), "an array of rows");
  const Eigen::Index rows = static_cast<Eigen::Index>(j.size());
  Eigen::Index cols = -1;
  Eigen::MatrixXd M;
  for (Eigen::Index i = 0; i < rows; ++i) {
    const nlohmann::json& row = j[static_cast<std::size_t>(i)];
    if (!row.is_array()) throw InputError(file, key, row.dump().substr(0, 60), "a row (array of numbers)");
    if (cols < 0) {
      cols = static_cast<Eigen::Index>(row.size());
      M.resize(rows, cols);
    }
    if (static_cast<Eigen::Index>(row.size()) != cols) {
      throw InputError(file, key, row.dump().substr(0, 60), "rows of equal length");
    }
    for (Eigen::Index k = 0; k < cols; ++k) {
      const nlohmann::json& v = row[static_cast<std::size_t>(k)];
      if (!v.is_number()) throw InputError(file, key, v.dump().substr(0, 60), "a number");
      M(i, k) = v.get<double>();
    }
  }
  if (rows == 0) M.resize(0, rows_hint < 0 ? 0 : rows_hint);
  return M;
}

std::vector<std::string> NamesFromJson(const nlohmann::json& j, const char* key) {
  std::vector<std::string> out;
  if (j.contains(key) && j[key].is_array()) {
    for (const auto& v : j[key]) out.push_back(v.is_string() ? v.get<std::string>() : "");
  }
  return out;
}

// Largest relative difference of the two controllers' frequency responses (every input) on
// 64 frequencies up to Nyquist.
double ResponseDifference(const StateSpace& a, const StateSpace& b) {
  const double T = a.sample_time_s;
  double worst = 0.0;
  for (int k = 0; k < 64; ++k) {
    const double w = std::pow(10.0, -2.0 + (std::log10(M_PI / T) + 2.0) * k / 63.0);
    const std::complex<double> z = std::exp(std::complex<double>(0.0, w * T));
    auto response = [&](const StateSpace& s) {
      Eigen::RowVectorXcd g = s.D.row(0).cast<std::complex<double>>();
      if (s.num_states()) {
        const Eigen::MatrixXcd M =
            z * Eigen::MatrixXcd::Identity(s.num_states(), s.num_states()) - s.A.cast<std::complex<double>>();
        g += s.C.cast<std::complex<double>>() * M.partialPivLu().solve(s.B.cast<std::complex<double>>());
      }
      return g;
    };
    const Eigen::RowVectorXcd ga = response(a), gb = response(b);
    worst = std::max(worst, (ga - gb).norm() / std::max(ga.norm(), 1e-300));
  }
  return worst;
}

StateSpace RoundedToFloat(StateSpace s) {
  auto f = [](Eigen::MatrixXd& M) { M = M.cast<float>().cast<double>(); };
  f(s.A);
  f(s.B);
  f(s.C);
  f(s.D);
  return s;
}

struct AnalysisContext {
  bool available = false;
  std::string reason;
  Spec spec;
  std::vector<TruthModel> models;
  FeedbackSignals signals;
  double horizon_s = 1.5;
  std::optional<double> command_limit;
  std::optional<AntiWindup> config_anti_windup;
  NonlinearVerificationSettings nonlinear;  ///< the run config's `nonlinear` section
  std::optional<MechanicalNetwork> network;  ///< the problem's network (friction)
};

AnalysisContext LoadContext(const std::filesystem::path& folder) {
  AnalysisContext c;
  const std::filesystem::path config_path = folder / "config.yaml";
  std::error_code error;  // error_code overloads: no filesystem_error for names the OS refuses
  if (!std::filesystem::exists(config_path, error)) {
    c.reason = "no config.yaml in the result folder";
    return c;
  }
  try {
    const std::string text = ReadInputFile(config_path, InputFileKind::kConfig);
    const TuningConfig config = LoadTuningConfigString(text, config_path.string());
    c.spec = LoadSpec(config.problem_directory + "/spec.yaml");
    if (config.nonlinear.enabled) {
      c.network = LoadProblem(config.problem_directory, config.parameters_file).truth;
    }
    c.models = BuildTruthModels(config);
    c.signals = MakeEvaluationOptions(config, c.spec).signals;
    c.horizon_s = config.evaluation.horizon_s;
    c.command_limit = config.constraints.command_limit ? config.constraints.command_limit
                                                       : c.spec.command_limit_v;
    if (config.nonlinear.enabled) c.config_anti_windup = config.nonlinear.anti_windup;
    c.nonlinear = config.nonlinear;
    if (config.nonlinear.enabled && config.nonlinear.command_limit) c.command_limit = config.nonlinear.command_limit;
    c.available = !c.models.empty();
    if (!c.available) c.reason = "the config gives no truth model";
    return c;
  } catch (const InputError& e) {
    c.reason = std::string("config.yaml is not a tuning config this build can load: ") + e.what();
  }
  // An evaluation config: the truth model, with the parameters file when it has one.
  try {
    const std::string text = ReadInputFile(config_path, InputFileKind::kConfig);
    const EvaluationConfig config = LoadEvaluationConfigString(text, config_path.string());
    const Problem problem = LoadProblem(config.problem_directory, config.parameters_file);
    c.spec = problem.spec;
    c.network = problem.truth;
    TruthModel model;
    model.label = config.parameters_file.empty() ? "truth" : "truth_calibrated";
    model.plant = problem.truth.AssembleStateSpace();
    c.models.push_back(model);
    c.signals = MakeEvaluationOptions(config.evaluation, c.spec).signals;
    c.horizon_s = config.evaluation.horizon_s;
    c.command_limit = c.spec.command_limit_v;
    if (config.nonlinear.enabled) c.config_anti_windup = config.nonlinear.anti_windup;
    c.nonlinear = config.nonlinear;
    if (config.nonlinear.enabled && config.nonlinear.command_limit) c.command_limit = config.nonlinear.command_limit;
    c.available = true;
    c.reason.clear();
  } catch (const InputError& e) {
    c.reason += std::string("; nor an evaluation config: ") + e.what();
  }
  return c;
}

nlohmann::json NonlinearJson(const NonlinearSimulationResult& r, const Spec& spec) {
  StepMetricsOptions mo;
  mo.absolute_band = spec.settling_band_m;
  const StepMetrics m = ComputeStepMetrics(r.time_s, r.position_m, spec.travel_m, r.command, mo);
  const bool met = m.settling_time_absolute_s.has_value() &&
                   *m.settling_time_absolute_s <= spec.settling_time_s &&
                   m.overshoot_fraction <= spec.overshoot_fraction_max &&
                   m.steady_state_error <= spec.steady_state_error_max_m;
  return {{"step", ToJson(m)}, {"saturated_samples", r.saturated_samples}, {"spec_met", met}};
}

}  // namespace

bool ExportOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = text;
    return false;
  };
  for (const std::string& f : formats) {
    if (!kFormats.count(f)) return fail("format '" + f + "': expected one of c, coefficients, octave, python, all");
  }
  CCodeOptions c;
  c.name = name;
  if (!c.IsValid(error)) return false;
  if (word_length < 8 || word_length > 24) {
    return fail("word length " + std::to_string(word_length) + ": expected an integer in [8, 24]");
  }
  if (command_limit && !(*command_limit > 0.0)) return fail("command limit must be > 0");
  if (!(back_calculation_gain >= 0.0) || !std::isfinite(back_calculation_gain)) {
    return fail("back-calculation gain must be finite and >= 0");
  }
  return true;
}

std::string ExportOptions::output() const {
  if (!output_directory.empty()) return output_directory;
  std::string folder = result_directory;
  while (folder.size() > 1 && folder.back() == '/') folder.pop_back();
  return folder + "_export";
}

StateSpace StateSpaceFromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) throw InputError(file, "", j.dump().substr(0, 60), "a state-space object");
  for (const char* key : {"A", "B", "C", "D", "sample_time_s"}) {
    if (!j.contains(key)) throw InputError(file, key, "", "key '" + std::string(key) + "' (state space)");
  }
  StateSpace s;
  s.B = MatrixFromJson(j["B"], file, "B", -1);
  s.A = MatrixFromJson(j["A"], file, "A", 0);
  s.C = MatrixFromJson(j["C"], file, "C", 0);
  s.D = MatrixFromJson(j["D"], file, "D", -1);
  if (s.A.rows() == 0) s.A.resize(0, 0);
  if (s.B.rows() == 0) s.B.resize(0, s.D.cols());
  if (s.C.cols() == 0) s.C.resize(s.D.rows(), 0);
  if (!j["sample_time_s"].is_number()) throw InputError(file, "sample_time_s", j["sample_time_s"].dump().substr(0, 60), "a number");
  s.sample_time_s = j["sample_time_s"].get<double>();
  s.state_names = NamesFromJson(j, "state_names");
  s.input_names = NamesFromJson(j, "input_names");
  s.output_names = NamesFromJson(j, "output_names");
  std::string error;
  if (!s.IsValid(&error)) throw InputError(file, "", "", "a valid state space (" + error + ")");
  return s;
}

ExportOutcome RunExport(const ExportOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("command line", "", "", error);
  const std::filesystem::path folder = options.result_directory;
  const std::string controller_file = (folder / "controller.json").string();
  std::error_code status_error;  // error_code overload: a refused name is bad input, not exit 3
  if (!std::filesystem::is_regular_file(folder / "controller.json", status_error)) {
    throw InputError(controller_file, "", options.result_directory,
                     "a result folder of `frlq tune` or `frlq evaluate` holding controller.json");
  }
  nlohmann::json entries;
  try {
    entries = nlohmann::json::parse(ReadInputFile(controller_file, InputFileKind::kConfig));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(controller_file, "", "", std::string("valid JSON (") + e.what() + ")");
  }
  if (!entries.is_array() || entries.empty()) {
    throw InputError(controller_file, "", "", "a non-empty array of controller entries");
  }
  const nlohmann::json* entry = nullptr;
  std::string labels;
  // Each entry's label: its "design" (tune) or "model" (evaluate) string. Checked here, not left
  // to json::value(), which throws a type_error (an internal error, exit 3) for a non-object
  // entry or a non-string label.
  const auto label_of = [&](const nlohmann::json& e) {
    if (!e.is_object()) {
      throw InputError(controller_file, "", e.dump().substr(0, 60), "controller entries that are objects");
    }
    for (const char* key : {"design", "model"}) {
      if (!e.contains(key)) continue;
      if (!e[key].is_string()) throw InputError(controller_file, key, e[key].dump().substr(0, 60), "a string label");
      return e[key].get<std::string>();
    }
    return std::string();
  };
  for (const auto& e : entries) {
    const std::string label = label_of(e);
    labels += (labels.empty() ? "" : ", ") + label;
    if (options.design.empty() || label == options.design) {
      entry = &e;
      break;
    }
  }
  if (!entry) throw InputError(controller_file, "design", options.design, "one of: " + labels);
  if (!entry->contains("continuous") || !entry->contains("sampled")) {
    throw InputError(controller_file, "sampled", "",
                     "an entry with the continuous and the sampled controller (the run had no servo rate?)");
  }
  ExportOutcome out;
  out.continuous = StateSpaceFromJson((*entry)["continuous"], controller_file + " (continuous)");
  out.sampled = StateSpaceFromJson((*entry)["sampled"], controller_file + " (sampled)");
  if (!out.sampled.is_discrete() || out.sampled.num_outputs() != 1 || out.sampled.num_inputs() < 1) {
    throw InputError(controller_file, "sampled", "", "a discrete controller with one output");
  }
  const std::string label = label_of(*entry);

  const AnalysisContext context = LoadContext(folder);
  const AntiWindup anti_windup = options.anti_windup   ? *options.anti_windup
                                 : context.config_anti_windup ? *context.config_anti_windup
                                                              : AntiWindup::kClamping;
  const double limit = options.command_limit ? *options.command_limit
                       : context.command_limit ? *context.command_limit
                                               : std::numeric_limits<double>::infinity();
  // Which discretization made the sampled form: the one that reproduces it.
  ControllerDiscretization method = ControllerDiscretization::kZeroOrderHold;
  const double rate = 1.0 / out.sampled.sample_time_s;
  if (out.continuous.num_states() > 0) {
    const StateSpace zoh = DiscretizeController(out.continuous, rate, ControllerDiscretization::kZeroOrderHold);
    if ((zoh.A - out.sampled.A).norm() > 1e-9 * (1.0 + out.sampled.A.norm())) {
      method = ControllerDiscretization::kTustin;
    }
  }
  const Eigen::VectorXd L = out.continuous.num_states()
                                ? BackCalculationGain(out.continuous, rate, method, options.back_calculation_gain)
                                : Eigen::VectorXd();
  out.realization = MakeModalRealization(out.sampled, L);
  const ControllerRealization& r = out.realization;
  const Eigen::Index nc = r.system.num_states();

  nlohmann::json result{{"schema", "frlq.export_result"},
                        {"schema_version", kExportResultSchemaVersion},
                        {"source", options.result_directory},
                        {"controller_entry", label},
                        {"sample_time_s", r.system.sample_time_s},
                        {"num_states", nc},
                        {"inputs", r.system.input_names},
                        {"discretization", method == ControllerDiscretization::kTustin ? "tustin" : "zoh"},
                        {"realization", r.form},
                        {"transform_condition", JsonNumber(r.transform_condition)},
                        {"realization_response_difference_relative", JsonNumber(ResponseDifference(out.sampled, r.system))},
                        {"command_limit", JsonNumber(limit)},
                        {"anti_windup", ToString(anti_windup)},
                        {"back_calculation_gain_factor", options.back_calculation_gain}};

  // ---- analysis on the truth models ----
  Eigen::VectorXd state_peak = Eigen::VectorXd::Zero(nc);
  nlohmann::json analysis;
  FixedPointOptions fixed_options;
  fixed_options.coefficient_bits = options.word_length;
  if (std::isfinite(limit)) fixed_options.command_range = std::max(8.0 * limit, 1.0);
  std::vector<LoopStep> exact_steps;
  if (context.available) {
    analysis["status"] = "done";
    for (const TruthModel& model : context.models) {
      exact_steps.push_back(SimulateLoopStep(model.plant, r.system, context.signals, context.spec, context.horizon_s));
      if (nc) {
        state_peak = state_peak.cwiseMax(exact_steps.back().controller_states.cwiseAbs().rowwise().maxCoeff());
      }
    }
    // Nonlinear: the first truth model with the command limit, per anti-windup choice.
    nlohmann::json nonlinear = nlohmann::json::object();
    if (std::isfinite(limit)) {
      for (AntiWindup a : {AntiWindup::kNone, AntiWindup::kClamping, AntiWindup::kBackCalculation}) {
        if (a == AntiWindup::kBackCalculation && L.size() != nc) continue;
        NonlinearSimulationOptions no;
        no.command_limit = limit;
        no.horizon_s = context.horizon_s;
        no.anti_windup = a;
        no.back_calculation_gain = r.back_calculation_gain;
        const NonlinearSimulationResult sim =
            SimulateNonlinearLoop(context.models.front().plant, r.system, context.signals, context.spec.travel_m, no);
        nonlinear[ToString(a)] = NonlinearJson(sim, context.spec);
      }
      nonlinear["model"] = context.models.front().label;
      nonlinear["effects"] = "command limit only";
    }
    analysis["nonlinear_step"] = nonlinear;
    if (context.nonlinear.enabled && context.network) {
      // The run config's nonlinear verification (friction, encoder, its anti-windup) of the
      // exported controller on the first truth model.
      analysis["nonlinear_verification"] = VerifyNonlinear(
          context.nonlinear, *context.network, Eigen::VectorXd(), context.models.front().plant,
          out.continuous, context.spec, context.signals, rate, out.sampled.sample_time_s, method,
          context.horizon_s);
      analysis["nonlinear_verification"]["model"] = context.models.front().label;
    }
  } else {
    analysis["status"] = "skipped";
    analysis["reason"] = context.reason;
  }
  if (nc) {
    // Ranges: 8x the observed peaks; without a plant (or a state the step never moved), an l1
    // bound of the state impulse response for unit inputs.
    Eigen::VectorXd l1 = Eigen::VectorXd::Zero(nc);
    Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(nc, nc);
    for (int k = 0; k < 20000; ++k) {
      l1 += (Ak * r.system.B).cwiseAbs().rowwise().sum();
      Ak = (Ak * r.system.A).eval();
      if (Ak.norm() < 1e-12) break;
    }
    fixed_options.state_ranges.resize(nc);
    for (Eigen::Index i = 0; i < nc; ++i) {
      fixed_options.state_ranges[i] = state_peak[i] > 0.0 ? 8.0 * state_peak[i] : std::max(l1[i], 1e-6);
    }
  }
  out.fixed = QuantizeController(r, fixed_options);
  const StateSpace float_controller = RoundedToFloat(r.system);
  nlohmann::json quantization{
      {"word_length_bits", options.word_length},
      {"modal_fixed_point", ToJson(ComparePoles(Poles(r.system), Poles(out.fixed.quantized), r.system.sample_time_s))},
      {"direct_form_fixed_point", ToJson(DirectFormPoleMovement(r, options.word_length))},
      {"modal_float", ToJson(ComparePoles(Poles(r.system), Poles(float_controller), r.system.sample_time_s))},
      {"state_fraction_bits", out.fixed.state_fraction_bits},
      {"input_fraction_bits", out.fixed.input_fraction_bits},
      {"command_fraction_bits", out.fixed.command_fraction_bits},
      {"state_ranges", std::vector<double>(fixed_options.state_ranges.data(), fixed_options.state_ranges.data() + nc)}};
  if (nc == 0) {
    quantization["modal_fixed_point"] = nullptr;
    quantization["direct_form_fixed_point"] = nullptr;
    quantization["modal_float"] = nullptr;
  }
  if (context.available) {
    nlohmann::json models = nlohmann::json::array();
    for (std::size_t i = 0; i < context.models.size(); ++i) {
      const TruthModel& model = context.models[i];
      const LoopStep fl = SimulateLoopStep(model.plant, float_controller, context.signals, context.spec, context.horizon_s);
      const LoopStep fx = SimulateLoopStep(model.plant, out.fixed.quantized, context.signals, context.spec, context.horizon_s);
      models.push_back({{"model", model.label},
                        {"double", ToJson(exact_steps[i])},
                        {"float_coefficients", ToJson(fl)},
                        {"fixed_point_coefficients", ToJson(fx)},
                        {"fixed_point_max_position_difference_m",
                         JsonNumber((fx.position_m - exact_steps[i].position_m).cwiseAbs().maxCoeff())},
                        {"float_max_position_difference_m",
                         JsonNumber((fl.position_m - exact_steps[i].position_m).cwiseAbs().maxCoeff())}});
    }
    quantization["closed_loop"] = models;
  }
  analysis["quantization"] = quantization;
  result["analysis"] = analysis;

  // ---- files ----
  const std::set<std::string> formats = options.formats.empty() ? kFormats : options.formats;
  std::ostringstream provenance;
  provenance << "Source: " << options.result_directory << "/controller.json (entry " << label
             << "); see export.json beside the generated files.";
  CCodeOptions c;
  c.name = options.name;
  c.command_limit = limit;
  c.anti_windup = anti_windup;
  c.provenance = provenance.str();
  std::vector<std::string> written;
  auto add = [&](std::vector<GeneratedFile> files, const std::string& prefix) {
    for (auto& f : files) {
      f.name = prefix + f.name;
      written.push_back(f.name);
      out.files.push_back(std::move(f));
    }
  };
  if (formats.count("c")) {
    add(GenerateCCode(r, c), "c/");
    CCodeOptions f = c;
    f.name = options.name + "_float";
    f.scalar = CScalar::kFloat;
    add(GenerateCCode(r, f), "c/");
    if (options.fixed_point) {
      CCodeOptions x = c;
      x.name = options.name + "_fixed";
      add(GenerateFixedPointCCode(r, out.fixed, x), "c/");
    }
  }
  const std::string title = "frlq controller from " + options.result_directory + " (" + label + ")";
  if (formats.count("coefficients")) {
    add({{"coefficients.csv", CoefficientsCsv(r)}, {"coefficients.json", CoefficientsJson(r).dump(2) + "\n"}}, "");
  }
  if (formats.count("octave")) add({{"controller.m", OctaveScript(out.sampled, r, title)}}, "");
  if (formats.count("python")) add({{"controller.py", PythonScript(out.sampled, r, title)}}, "");
  result["files"] = written;
  out.result = result;
  return out;
}

void WriteExport(const ExportOptions& options, const ExportOutcome& outcome,
                 const Provenance& provenance) {
  ResultDirectory directory(options.output(), {"command line", "--output"});
  for (const GeneratedFile& f : outcome.files) directory.Write(f.name, f.contents);
  nlohmann::json result = outcome.result;
  result["provenance"] = provenance.ToJson();
  directory.Write("export.json", result.dump(2) + "\n");
  directory.Commit();
}

}  // namespace frlq
