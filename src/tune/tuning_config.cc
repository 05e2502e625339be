#include "tune/tuning_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/checked_conversion.h"
#include "core/count_limits.h"
#include "core/deprecated_key.h"
#include "core/input_error.h"
#include "core/input_file.h"
#include "core/result_directory.h"
#include "model/spec.h"
#include "tune/design_directions.h"

namespace frlq {
namespace {
// Largest models.parameter_samples.count: each sample is one more truth model evaluated at every
// optimizer step (the shipped configs use none; 1000 is already a day of tuning).
constexpr int kMaxParameterSamples = 1000;
}  // namespace

const char* ToString(TuningObjective objective) {
  switch (objective) {
    case TuningObjective::kSettlingTime:
      return "settling_time";
    case TuningObjective::kFeedbackDisturbance:
      return "feedback_disturbance";
    case TuningObjective::kForwardDisturbance:
      return "forward_disturbance";
    case TuningObjective::kPeakCommand:
      return "peak_command";
    case TuningObjective::kTrackingError:
      return "tracking_error";
  }
  return "?";
}

const char* ToString(GradientMethod method) {
  return method == GradientMethod::kExact ? "exact" : "finite_difference";
}

// Every objective has exact gradients (the settling time's is that of its interpolated band
// crossing, a generalized derivative where it kinks or jumps: TuningProblem::SettlingTimeGradient);
// only the design can lack them.
std::string ExactGradientsUnsupported(const TuningConfig& config) {
  return DesignDirectionsUnsupported(config.design);
}

bool IsSmooth(TuningObjective objective) {
  // Settling time jumps with the sample at which the response enters the band; the peak command
  // is a max over samples (kinks where the arg-max changes). The disturbance amplitudes are
  // |T(jw)|·A, smooth in the gains, and the tracking error is an integral of a smooth function.
  return objective == TuningObjective::kFeedbackDisturbance ||
         objective == TuningObjective::kForwardDisturbance ||
         objective == TuningObjective::kTrackingError;
}

const char* ToString(ConstraintFormulation formulation) {
  return formulation == ConstraintFormulation::kMetrics ? "metrics" : "sampled";
}

namespace {

bool IsSpecWord(const YamlView& node) {
  return node.node().IsScalar() && node.node().Scalar() == "spec";
}

std::string Number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

// How a limit may be tightened: an upper limit (settling time, overshoot, ...) only downwards, a
// minimum (margins) only upwards.
enum class LimitKind { kUpper, kMinimum };

// The limit `key` of the constraints section against the spec's value: absent or "spec" -> the
// spec's; a number -> that, when at least as strict (InputError otherwise), recorded in
// `tightened` when it differs. The spec is the one source of truth for "meets the spec".
std::optional<double> ResolveLimit(const YamlView& constraints, const char* key,
                                   std::optional<double> spec_value, LimitKind kind,
                                   std::vector<TightenedLimit>& tightened) {
  if (!constraints.Has(key) || IsSpecWord(constraints.Required(key))) return spec_value;
  const YamlView node = constraints.Required(key);
  const double value = kind == LimitKind::kUpper && std::string(key) == "overshoot_fraction_max"
                           ? node.AsNonNegativeDouble()
                           : node.AsPositiveDouble();
  if (spec_value) {
    const bool looser = kind == LimitKind::kUpper ? value > *spec_value : value < *spec_value;
    if (looser) {
      node.Fail(std::string(kind == LimitKind::kUpper ? "at most" : "at least") +
                " the spec's " + key + " = " + Number(*spec_value) +
                " (a config may tighten the problem's spec.yaml, never loosen it)");
    }
    if (value == *spec_value) return value;
  }
  tightened.push_back({key, spec_value, value});
  return value;
}

void ReadOptimizer(const YamlView& node, TuningConfig& config) {
  node.CheckKeys({"backend", "seed", "num_starts", "replacement_starts", "max_evaluations",
                  "max_time_s", "x_relative_tolerance", "f_relative_tolerance",
                  "constraint_tolerance", "nlopt", "ipopt", "gradients"});
  config.backend = node.Required("backend").AsChoice({"nlopt", "ipopt"});
  if (node.Has("gradients")) {
    config.gradients_explicit =
        node.Required("gradients").AsChoice({"exact", "finite_difference"}) == "exact";
    config.gradients = config.gradients_explicit ? GradientMethod::kExact
                                                 : GradientMethod::kFiniteDifference;
  }
  OptimizerOptions& o = config.optimizer;
  if (node.Has("seed")) {
    // A seed is an integer; 1.5 would silently become 1 (and 1e300 an undefined cast).
    const std::optional<std::int64_t> seed =
        IntegerInRange(node.Required("seed").AsNonNegativeDouble(), 0, std::int64_t{1} << 53);
    if (!seed) node.Required("seed").Fail("an integer in [0, 2^53]");
    o.seed = static_cast<std::uint64_t>(*seed);
  }
  o.num_starts = node.GetInt("num_starts", o.num_starts);
  o.replacement_starts = node.GetInt("replacement_starts", o.replacement_starts);
  if (node.Has("max_evaluations")) o.max_evaluations = node.Required("max_evaluations").AsInt();
  o.max_time_s = node.GetDouble("max_time_s", o.max_time_s);
  o.x_relative_tolerance = node.GetDouble("x_relative_tolerance", o.x_relative_tolerance);
  o.f_relative_tolerance = node.GetDouble("f_relative_tolerance", o.f_relative_tolerance);
  o.constraint_tolerance = node.GetDouble("constraint_tolerance", o.constraint_tolerance);
  std::string error;
  if (!o.IsValid(&error)) node.Fail("valid optimizer options (" + error + ")");
  if (auto n = node.Optional("nlopt")) {
    n->CheckKeys({"global_algorithm", "local_algorithm", "global_max_evaluations",
                  "local_max_evaluations", "population", "local_initial_step_fraction",
                  "polish_restarts", "polish_tolerance", "constraint_block_size"});
    NLoptOptions& nl = config.nlopt;
    nl.global_algorithm = n->GetString("global_algorithm", nl.global_algorithm);
    nl.local_algorithm = n->GetString("local_algorithm", nl.local_algorithm);
    nl.global_max_evaluations = n->GetInt("global_max_evaluations", nl.global_max_evaluations);
    nl.local_max_evaluations = n->GetInt("local_max_evaluations", nl.local_max_evaluations);
    nl.population = n->GetInt("population", nl.population);
    nl.local_initial_step_fraction =
        n->GetDouble("local_initial_step_fraction", nl.local_initial_step_fraction);
    nl.polish_restarts = n->GetInt("polish_restarts", nl.polish_restarts);
    nl.polish_tolerance = n->GetDouble("polish_tolerance", nl.polish_tolerance);
    nl.constraint_block_size = n->GetInt("constraint_block_size", nl.constraint_block_size);
    if (!nl.IsValid(&error)) n->Fail("valid NLopt options (" + error + ")");
  }
  if (auto i = node.Optional("ipopt")) {
    i->CheckKeys({"tol", "acceptable_tol", "acceptable_iter", "max_iter", "mu_strategy",
                  "limited_memory_max_history"});
    IpoptOptions& ip = config.ipopt;
    ip.tol = i->GetDouble("tol", ip.tol);
    ip.acceptable_tol = i->GetDouble("acceptable_tol", ip.acceptable_tol);
    ip.acceptable_iter = i->GetInt("acceptable_iter", ip.acceptable_iter);
    ip.max_iter = i->GetInt("max_iter", ip.max_iter);
    ip.mu_strategy = i->GetString("mu_strategy", ip.mu_strategy);
    ip.limited_memory_max_history =
        i->GetInt("limited_memory_max_history", ip.limited_memory_max_history);
    if (!ip.IsValid(&error)) i->Fail("valid Ipopt options (" + error + ")");
  }
}

// The `verification` section. The landscape names must be free variables of the design (read
// before this), so that a typo fails here, before any tuning time is spent.
void ReadVerification(const YamlView& node, TuningConfig& config) {
  node.CheckKeys({"samples", "seed", "objective_tolerance", "landscape", "landscape_points"});
  VerificationSettings& v = config.verification;
  v.enabled = true;
  if (node.Has("samples")) {
    const YamlView samples = node.Required("samples");
    v.samples = samples.AsInt();
    if (v.samples < 1 || v.samples > kMaxVerificationSamples) {
      samples.Fail("a sample count in [1, " + std::to_string(kMaxVerificationSamples) + "]");
    }
  }
  if (node.Has("seed")) {
    const std::optional<std::int64_t> seed =
        IntegerInRange(node.Required("seed").AsNonNegativeDouble(), 0, std::int64_t{1} << 53);
    if (!seed) node.Required("seed").Fail("an integer in [0, 2^53]");
    v.seed = static_cast<std::uint64_t>(*seed);
  }
  if (node.Has("objective_tolerance")) {
    const YamlView tolerance = node.Required("objective_tolerance");
    v.objective_tolerance = tolerance.AsNonNegativeDouble();
    if (v.objective_tolerance >= 1.0) tolerance.Fail("a relative tolerance in [0, 1)");
  }
  if (node.Has("landscape_points")) {
    const YamlView points = node.Required("landscape_points");
    v.landscape_points = points.AsInt();
    if (v.landscape_points != 0 && (v.landscape_points < 3 || v.landscape_points > 201)) {
      points.Fail("0 (no landscape) or a grid size in [3, 201]");
    }
  }
  const std::vector<std::string> free = config.design.free_names();
  std::string known;
  for (const std::string& name : free) known += (known.empty() ? "" : ", ") + name;
  if (node.Has("landscape")) {
    const YamlView landscape = node.Required("landscape");
    if (!landscape.IsSequence()) landscape.Fail("a list of two free design variables");
    const std::vector<YamlView> names = landscape.Elements();
    if (names.size() != 2) landscape.Fail("a list of two free design variables");
    for (const YamlView& name : names) {
      const std::string text = name.AsString();
      if (std::find(free.begin(), free.end(), text) == free.end()) {
        name.Fail("a free design variable (one of: " + (known.empty() ? "none" : known) + ")");
      }
      v.landscape.push_back(text);
    }
    if (v.landscape[0] == v.landscape[1]) names[1].Fail("a variable other than " + v.landscape[0]);
  }
}

}  // namespace

TuningConfig LoadTuningConfig(const std::string& path) {
  return LoadTuningConfigString(ReadInputFile(path, InputFileKind::kConfig), path);
}

TuningConfig LoadTuningConfigString(const std::string& text, const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  root.CheckKeys({"output_directory", "problem", "parameters_file", "parameter_values",
                  "parameters", "parameter_overrides", "design_model", "design", "models",
                  "evaluation", "objective", "constraints", "formulation", "optimizer",
                  "description", "nonlinear", "verification"});
  // Free text for the reader; still text, not a structure that was meant as a key.
  if (auto description = root.Optional("description")) (void)description->AsString();
  TuningConfig config;
  config.path = file_label;
  config.text = text;
  config.output_directory = root.Required("output_directory").AsString();
  config.problem_directory = root.Required("problem").AsString();
  if (auto file = OptionalRenamed(root, "parameters_file", "parameters")) {
    config.parameters_file = file->AsString();
  }
  if (auto values = OptionalRenamed(root, "parameter_values", "parameter_overrides")) {
    for (const auto& [name, value] : values->Entries()) {
      config.parameter_values[name] = value.AsDouble();
    }
  }
  config.design_model = root.GetString("design_model", "");
  config.design = DesignSpace::FromYaml(root.Required("design"));

  if (auto models = root.Optional("models")) {
    // The first release's one-parameter sweep, "<name>s_m: [...]" sweeping parameter
    // "<name>_m", is deprecated: accepted for one release with a warning, for any parameter
    // name. The raw node is scanned, not Entries() (the key recorder must not see `models` as a
    // map of free names); the recorder gets the pattern the doc lists.
    if (YamlKeyRecorder* recorder = YamlKeyRecorder::Active()) {
      recorder->RecordKey(models->file(), models->path(), "<name>s_m");
    }
    std::vector<std::string> allowed = {"sweep", "samples", "parameter_samples",
                                        "from_identification"};
    std::vector<ParameterSweep> deprecated_sweeps;
    if (models->IsMap()) {
      for (const auto& entry : models->node()) {
        if (!entry.first.IsScalar()) continue;  // CheckKeys below names it
        const std::string key = entry.first.Scalar();
        const bool known = std::find(allowed.begin(), allowed.end(), key) != allowed.end();
        if (known || key.size() <= 3 || key.compare(key.size() - 3, 3, "s_m") != 0) continue;
        std::string parameter = key;
        parameter.erase(parameter.size() - 3, 1);  // "...s_m" -> "..._m"
        const YamlView old = models->Required(key);
        if (models->Has("sweep")) {
          old.Fail("only one of 'sweep' and its deprecated form '" + key + "'");
        }
        WarnDeprecatedKey(file_label, "models." + key, "models.sweep." + parameter);
        ParameterSweep sweep_entry{parameter, old.AsDoubleVector()};
        if (sweep_entry.values.empty()) old.Fail("at least one value");
        deprecated_sweeps.push_back(std::move(sweep_entry));
        allowed.push_back(key);
      }
    }
    models->CheckKeys(allowed);
    if (auto sweep = models->Optional("sweep")) {
      if (!sweep->IsMap()) sweep->Fail("a map of parameter name -> list of values");
      for (const auto& [name, values] : sweep->Entries()) {
        ParameterSweep entry{name, values.AsDoubleVector()};
        if (entry.values.empty()) values.Fail("at least one value");
        config.models.sweep.push_back(std::move(entry));
      }
    }
    for (ParameterSweep& entry : deprecated_sweeps) config.models.sweep.push_back(std::move(entry));
    if (auto samples = OptionalRenamed(*models, "samples", "parameter_samples")) {
      samples->CheckKeys({"count", "seed", "relative_sd"});
      config.models.parameter_sample_count = samples->GetInt("count", 0);
      // Every sample is one more truth model evaluated at every optimizer step.
      if (config.models.parameter_sample_count < 0 ||
          config.models.parameter_sample_count > kMaxParameterSamples) {
        samples->Required("count").Fail("an integer in [0, " +
                                        std::to_string(kMaxParameterSamples) + "]");
      }
      const std::optional<std::int64_t> seed =
          IntegerInRange(samples->GetDouble("seed", 1.0), 0, std::int64_t{1} << 53);
      if (!seed) samples->Required("seed").Fail("an integer in [0, 2^53]");
      config.models.parameter_sample_seed = static_cast<std::uint64_t>(*seed);
      if (auto sd = samples->Optional("relative_sd")) {
        for (const auto& [name, value] : sd->Entries()) {
          config.models.parameter_relative_sd[name] = value.AsPositiveDouble();
        }
      }
      if (config.models.parameter_sample_count > 0 && config.models.parameter_relative_sd.empty()) {
        samples->Fail("relative_sd for at least one parameter when count > 0");
      }
    }
    // Truth models drawn from an identification result's covariance (issue 10 item 6); the file
    // itself is read when the models are built (BuildTruthModels), like parameters_file.
    if (auto fit = models->Optional("from_identification")) {
      fit->CheckKeys({"file", "samples", "seed", "validation_samples"});
      config.models.identification_file = fit->Required("file").AsString();
      if (config.models.identification_file.empty()) fit->Required("file").Fail("a path");
      config.models.identification_sample_count = fit->GetInt("samples", 0);
      if (config.models.identification_sample_count < 0 ||
          config.models.identification_sample_count > kMaxParameterSamples) {
        fit->Required("samples").Fail("an integer in [0, " +
                                      std::to_string(kMaxParameterSamples) + "]");
      }
      const std::optional<std::int64_t> seed =
          IntegerInRange(fit->GetDouble("seed", 1.0), 0, std::int64_t{1} << 53);
      if (!seed) fit->Required("seed").Fail("an integer in [0, 2^53]");
      config.models.identification_seed = static_cast<std::uint64_t>(*seed);
      config.models.validation_sample_count =
          fit->GetInt("validation_samples", config.models.validation_sample_count);
      if (config.models.validation_sample_count < 0 ||
          config.models.validation_sample_count > 10000) {
        fit->Required("validation_samples").Fail("an integer in [0, 10000]");
      }
    }
  }

  if (auto e = root.Optional("evaluation")) {
    e->CheckKeys({"horizon_s", "sample_time_s", "servo_rate_hz", "discretization",
                  "position_output", "velocity_output", "performance_output"});
    EvaluationSettings& s = config.evaluation;
    s.horizon_s = e->GetPositiveDouble("horizon_s", s.horizon_s);
    s.sample_time_s = e->GetPositiveDouble("sample_time_s", s.sample_time_s);
    if (e->Has("servo_rate_hz"))
      s.servo_rate_hz = e->Required("servo_rate_hz").AsNonNegativeDouble();
    if (e->Has("discretization")) {
      s.discretization = e->Required("discretization").AsChoice({"zoh", "tustin"});
    }
    s.position_output = e->GetString("position_output", s.position_output);
    s.velocity_output = e->GetString("velocity_output", s.velocity_output);
    s.performance_output = e->GetString("performance_output", s.performance_output);
    if (s.horizon_s < 10 * s.sample_time_s) {
      e->Required("horizon_s").Fail("a horizon of at least 10 samples");
    }
    // Samples per simulated response must fit in memory and in an integer (a typo such as
    // servo_rate_hz: 1e308 or horizon_s: 1e308 is an input error, not an undefined cast).
    const double step_s = s.servo_rate_hz > 0.0 ? 1.0 / s.servo_rate_hz : s.sample_time_s;
    if (!IntegerInRange(std::floor(s.horizon_s / step_s) + 1, 2, kMaxTimeSamples)) {
      // Blame the rate (or sample time) when the horizon would fit at 1 kHz, else the horizon.
      const bool horizon_reasonable = s.horizon_s * 1000.0 <= kMaxTimeSamples;
      const char* key = !horizon_reasonable       ? "horizon_s"
                        : s.servo_rate_hz > 0.0   ? "servo_rate_hz"
                                                  : "sample_time_s";
      if (!e->Has(key)) key = "horizon_s";
      e->Required(key).Fail("at most " + std::to_string(kMaxTimeSamples) +
                            " samples per response (horizon_s / sample period)");
    }
  }

  const std::string objective =
      root.Required("objective")
          .AsChoice({"settling_time", "feedback_disturbance", "forward_disturbance", "peak_command",
                     "tracking_error"});
  for (TuningObjective o : {TuningObjective::kSettlingTime, TuningObjective::kFeedbackDisturbance,
                            TuningObjective::kForwardDisturbance, TuningObjective::kPeakCommand,
                            TuningObjective::kTrackingError}) {
    if (objective == ToString(o)) config.objective = o;
  }

  // A problem key that names no problem folder is this config's error (key `problem`), not the
  // missing spec file's: the user must learn which file and key to fix.
  {
    std::error_code error;
    if (!std::filesystem::is_regular_file(config.problem_directory + "/spec.yaml", error)) {
      root.Required("problem").Fail(
          std::filesystem::is_directory(config.problem_directory, error)
              ? "a problem folder holding spec.yaml (this folder has none)"
              : "a problem folder holding spec.yaml (no such folder)");
    }
  }
  const Spec spec = LoadSpec(config.problem_directory + "/spec.yaml");
  // The constraints section is optional: without it the optimizer enforces the spec as it is.
  const YamlView constraints = root.Has("constraints")
                                   ? root.Required("constraints")
                                   : YamlView::LoadString("{}", file_label + " (constraints)");
  constraints.CheckKeys({"settling_time_s", "settling_band_m", "overshoot_fraction_max",
                         "steady_state_error_max_m", "command_limit_v", "phase_margin_deg_min",
                         "gain_margin_db_min", "constraint_sample_time_s", "constraint_margin",
                         "constraint_window_s"});
  TuningConstraints& c = config.constraints;
  std::vector<TightenedLimit>& t = c.tightened;
  c.settling_time_s =
      *ResolveLimit(constraints, "settling_time_s", spec.settling_time_s, LimitKind::kUpper, t);
  c.settling_band_m =
      *ResolveLimit(constraints, "settling_band_m", spec.settling_band_m, LimitKind::kUpper, t);
  c.overshoot_fraction_max = *ResolveLimit(constraints, "overshoot_fraction_max",
                                           spec.overshoot_fraction_max, LimitKind::kUpper, t);
  c.steady_state_error_max_m = *ResolveLimit(constraints, "steady_state_error_max_m",
                                             spec.steady_state_error_max_m, LimitKind::kUpper, t);
  c.command_limit =
      ResolveLimit(constraints, "command_limit_v", spec.command_limit_v, LimitKind::kUpper, t);
  c.phase_margin_deg_min = ResolveLimit(constraints, "phase_margin_deg_min",
                                        spec.phase_margin_deg_min, LimitKind::kMinimum, t);
  c.gain_margin_db_min = ResolveLimit(constraints, "gain_margin_db_min", spec.gain_margin_db_min,
                                      LimitKind::kMinimum, t);
  c.constraint_sample_time_s =
      constraints.GetPositiveDouble("constraint_sample_time_s", c.constraint_sample_time_s);
  if (constraints.Has("constraint_window_s")) {
    c.constraint_window_s = constraints.Required("constraint_window_s").AsNonNegativeDouble();
    if (*c.constraint_window_s > config.evaluation.horizon_s) {
      constraints.Required("constraint_window_s")
          .Fail("a window no longer than the horizon (evaluation.horizon_s = " +
                std::to_string(config.evaluation.horizon_s) + "); 0 = every sample its own row");
    }
  }
  if (constraints.Has("constraint_margin")) {
    c.constraint_margin = constraints.Required("constraint_margin").AsNonNegativeDouble();
    if (c.constraint_margin >= 0.1)
      constraints.Required("constraint_margin").Fail("a margin < 0.1");
  }
  if (c.settling_time_s >= config.evaluation.horizon_s) {
    (constraints.Has("settling_time_s") ? constraints.Required("settling_time_s")
                                        : root)
        .Fail("a settling time shorter than the horizon (evaluation.horizon_s = " +
              std::to_string(config.evaluation.horizon_s) + ")");
  }

  const YamlView optimizer = root.Required("optimizer");
  ReadOptimizer(optimizer, config);

  config.formulation = ConstraintFormulation::kSampled;  // for every backend: see tuning_config.h
  if (root.Has("formulation")) {
    config.formulation = root.Required("formulation").AsChoice({"metrics", "sampled"}) == "metrics"
                             ? ConstraintFormulation::kMetrics
                             : ConstraintFormulation::kSampled;
  }
  if (config.backend == "ipopt") {
    // Ipopt is a gradient-based interior-point method: a non-smooth objective or the
    // metric-based constraints (settling time jumps between samples) break its line search.
    // The settling-time objective is admitted: it is continuous with exact gradients except
    // where a lobe of the response touches the band, and Ipopt reaches a better point in fewer
    // evaluations than NLopt (measured on the first-order FRLQ tune at the centre position:
    // 0.3429 s in 691 evaluations against 0.3511 s in 4517). Its optimum sits on such a jump,
    // so Ipopt usually stops on max_iter, reported as not converged.
    if (!IsSmooth(config.objective) && config.objective != TuningObjective::kSettlingTime) {
      root.Required("objective")
          .Fail(
              "a smooth objective for the Ipopt backend (feedback_disturbance, "
              "forward_disturbance, tracking_error or settling_time); use NLopt for " +
              std::string(ToString(config.objective)));
    }
    if (config.formulation != ConstraintFormulation::kSampled) {
      root.Required("formulation").Fail("formulation: sampled with the Ipopt backend");
    }
  }
  if (config.gradients_explicit) {
    const std::string unsupported = ExactGradientsUnsupported(config);
    if (!unsupported.empty()) {
      optimizer.Required("gradients")
          .Fail("finite_difference for this design (exact gradients: " + unsupported + ")");
    }
  }
  if (auto n = root.Optional("nonlinear")) config.nonlinear = LoadNonlinearVerificationSettings(*n);
  if (auto v = root.Optional("verification")) ReadVerification(*v, config);
  // Without named variables the landscape is over the first two free ones (none with fewer).
  VerificationSettings& v = config.verification;
  const std::vector<std::string> free = config.design.free_names();
  if (v.landscape.empty() && v.landscape_points > 0 && free.size() >= 2) {
    v.landscape = {free[0], free[1]};
  }
  return config;
}

double EffectiveConstraintWindowS(const TuningConfig& config) {
  if (config.constraints.constraint_window_s) return *config.constraints.constraint_window_s;
  // Per-sample rows for NLopt: COBYLA's linear models lose reliability on the kinks of a
  // maximum (measured with NLoptOptions::constraint_block_size, optimizer_options.h).
  return config.backend == "ipopt" ? kDefaultIpoptConstraintWindowS : 0.0;
}

void EnableVerification(TuningConfig& config, long long samples) {
  if (samples < 1 || samples > kMaxVerificationSamples) {
    throw InputError("", "--verify", std::to_string(samples),
                     "a sample count in [1, " + std::to_string(kMaxVerificationSamples) + "]");
  }
  config.verification.enabled = true;
  config.verification.samples = static_cast<int>(samples);
}

}  // namespace frlq
