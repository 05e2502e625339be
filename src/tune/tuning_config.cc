#include "tune/tuning_config.h"

#include "core/input_error.h"
#include "core/result_directory.h"
#include "model/spec.h"

namespace frlq {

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

double SpecOr(const YamlView& constraints, const char* key, double spec_value) {
  const YamlView node = constraints.Required(key);
  if (node.node().IsScalar() && node.node().Scalar() == "spec") return spec_value;
  return node.AsPositiveDouble();
}

std::optional<double> OptionalLimit(const YamlView& constraints, const char* key,
                                    std::optional<double> spec_value) {
  if (!constraints.Has(key)) return std::nullopt;
  const YamlView node = constraints.Required(key);
  if (node.node().IsScalar() && node.node().Scalar() == "spec") {
    if (!spec_value) node.Fail("a number (the spec sets no such limit)");
    return spec_value;
  }
  return node.AsPositiveDouble();
}

void ReadOptimizer(const YamlView& node, TuningConfig& config) {
  node.CheckKeys({"backend", "seed", "num_starts", "max_evaluations", "max_time_s",
                  "x_relative_tolerance", "f_relative_tolerance", "constraint_tolerance", "nlopt",
                  "ipopt"});
  config.backend = node.Required("backend").AsChoice({"nlopt", "ipopt"});
  OptimizerOptions& o = config.optimizer;
  if (node.Has("seed")) {
    const double seed = node.Required("seed").AsNonNegativeDouble();
    o.seed = static_cast<std::uint64_t>(seed);
  }
  o.num_starts = node.GetInt("num_starts", o.num_starts);
  if (node.Has("max_evaluations")) o.max_evaluations = node.Required("max_evaluations").AsInt();
  o.max_time_s = node.GetDouble("max_time_s", o.max_time_s);
  o.x_relative_tolerance = node.GetDouble("x_relative_tolerance", o.x_relative_tolerance);
  o.f_relative_tolerance = node.GetDouble("f_relative_tolerance", o.f_relative_tolerance);
  o.constraint_tolerance = node.GetDouble("constraint_tolerance", o.constraint_tolerance);
  std::string error;
  if (!o.IsValid(&error)) node.Fail("valid optimizer options (" + error + ")");
  if (auto n = node.Optional("nlopt")) {
    n->CheckKeys({"global_algorithm", "local_algorithm", "global_max_evaluations",
                  "local_max_evaluations", "population", "local_initial_step_fraction"});
    NLoptOptions& nl = config.nlopt;
    nl.global_algorithm = n->GetString("global_algorithm", nl.global_algorithm);
    nl.local_algorithm = n->GetString("local_algorithm", nl.local_algorithm);
    nl.global_max_evaluations = n->GetInt("global_max_evaluations", nl.global_max_evaluations);
    nl.local_max_evaluations = n->GetInt("local_max_evaluations", nl.local_max_evaluations);
    nl.population = n->GetInt("population", nl.population);
    nl.local_initial_step_fraction =
        n->GetDouble("local_initial_step_fraction", nl.local_initial_step_fraction);
    if (!nl.IsValid(&error)) n->Fail("valid NLopt options (" + error + ")");
  }
  if (auto i = node.Optional("ipopt")) {
    i->CheckKeys({"tol", "acceptable_tol", "acceptable_iter", "max_iter", "mu_strategy"});
    IpoptOptions& ip = config.ipopt;
    ip.tol = i->GetDouble("tol", ip.tol);
    ip.acceptable_tol = i->GetDouble("acceptable_tol", ip.acceptable_tol);
    ip.acceptable_iter = i->GetInt("acceptable_iter", ip.acceptable_iter);
    ip.max_iter = i->GetInt("max_iter", ip.max_iter);
    ip.mu_strategy = i->GetString("mu_strategy", ip.mu_strategy);
    if (!ip.IsValid(&error)) i->Fail("valid Ipopt options (" + error + ")");
  }
}

}  // namespace

TuningConfig LoadTuningConfig(const std::string& path) {
  return LoadTuningConfigString(ReadWholeFile(path), path);
}

TuningConfig LoadTuningConfigString(const std::string& text, const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  root.CheckKeys({"output_directory", "problem", "parameters", "parameter_overrides",
                  "design_model", "design", "models", "evaluation", "objective", "constraints",
                  "formulation", "optimizer", "description"});
  TuningConfig config;
  config.path = file_label;
  config.text = text;
  config.output_directory = root.Required("output_directory").AsString();
  config.problem_directory = root.Required("problem").AsString();
  config.parameters_file = root.GetString("parameters", "");
  if (auto overrides = root.Optional("parameter_overrides")) {
    for (const auto& [name, value] : overrides->Entries()) {
      config.parameter_overrides[name] = value.AsDouble();
    }
  }
  config.design_model = root.GetString("design_model", "");
  config.design = DesignSpace::FromYaml(root.Required("design"));

  if (auto models = root.Optional("models")) {
    models->CheckKeys({"carriage_offsets_m", "parameter_samples"});
    if (models->Has("carriage_offsets_m")) {
      config.models.carriage_offsets_m = models->Required("carriage_offsets_m").AsDoubleVector();
      if (config.models.carriage_offsets_m.empty()) {
        models->Required("carriage_offsets_m").Fail("at least one carriage offset");
      }
    }
    if (auto samples = models->Optional("parameter_samples")) {
      samples->CheckKeys({"count", "seed", "relative_sd"});
      config.models.parameter_sample_count = samples->GetInt("count", 0);
      if (config.models.parameter_sample_count < 0) samples->Required("count").Fail("count >= 0");
      config.models.parameter_sample_seed =
          static_cast<std::uint64_t>(samples->GetDouble("seed", 1.0));
      if (auto sd = samples->Optional("relative_sd")) {
        for (const auto& [name, value] : sd->Entries()) {
          config.models.parameter_relative_sd[name] = value.AsPositiveDouble();
        }
      }
      if (config.models.parameter_sample_count > 0 && config.models.parameter_relative_sd.empty()) {
        samples->Fail("relative_sd for at least one parameter when count > 0");
      }
    }
  }

  if (auto e = root.Optional("evaluation")) {
    e->CheckKeys({"horizon_s", "sample_time_s", "servo_rate_hz", "discretization",
                  "position_output", "velocity_output", "performance_output",
                  "disturbance_frequency_rad_s", "disturbance_amplitude_counts"});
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
    s.disturbance_frequency_rad_s =
        e->GetPositiveDouble("disturbance_frequency_rad_s", s.disturbance_frequency_rad_s);
    s.disturbance_amplitude_counts =
        e->GetPositiveDouble("disturbance_amplitude_counts", s.disturbance_amplitude_counts);
    if (s.horizon_s < 10 * s.sample_time_s) {
      e->Required("horizon_s").Fail("a horizon of at least 10 samples");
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

  const Spec spec = LoadSpec(config.problem_directory + "/spec.yaml");
  const YamlView constraints = root.Required("constraints");
  constraints.CheckKeys({"settling_time_s", "settling_band_m", "overshoot_fraction_max",
                         "steady_state_error_max_m", "command_limit_v", "phase_margin_deg_min",
                         "gain_margin_db_min", "constraint_sample_time_s", "constraint_margin"});
  TuningConstraints& c = config.constraints;
  c.settling_time_s = SpecOr(constraints, "settling_time_s", spec.settling_time_s);
  c.settling_band_m = constraints.Has("settling_band_m")
                          ? SpecOr(constraints, "settling_band_m", spec.settling_band_m)
                          : spec.settling_band_m;
  c.overshoot_fraction_max =
      SpecOr(constraints, "overshoot_fraction_max", spec.overshoot_fraction_max);
  c.steady_state_error_max_m =
      SpecOr(constraints, "steady_state_error_max_m", spec.steady_state_error_max_m);
  c.command_limit = OptionalLimit(constraints, "command_limit_v", spec.command_limit_v);
  c.phase_margin_deg_min = OptionalLimit(constraints, "phase_margin_deg_min", std::nullopt);
  c.gain_margin_db_min = OptionalLimit(constraints, "gain_margin_db_min", std::nullopt);
  c.constraint_sample_time_s =
      constraints.GetPositiveDouble("constraint_sample_time_s", c.constraint_sample_time_s);
  if (constraints.Has("constraint_margin")) {
    c.constraint_margin = constraints.Required("constraint_margin").AsNonNegativeDouble();
    if (c.constraint_margin >= 0.1)
      constraints.Required("constraint_margin").Fail("a margin < 0.1");
  }
  if (c.settling_time_s >= config.evaluation.horizon_s) {
    constraints.Required("settling_time_s")
        .Fail("a settling time shorter than the horizon (evaluation.horizon_s = " +
              std::to_string(config.evaluation.horizon_s) + ")");
  }

  const YamlView optimizer = root.Required("optimizer");
  ReadOptimizer(optimizer, config);

  config.formulation =
      config.backend == "ipopt" ? ConstraintFormulation::kSampled : ConstraintFormulation::kMetrics;
  if (root.Has("formulation")) {
    config.formulation = root.Required("formulation").AsChoice({"metrics", "sampled"}) == "metrics"
                             ? ConstraintFormulation::kMetrics
                             : ConstraintFormulation::kSampled;
  }
  if (config.backend == "ipopt") {
    // Ipopt is a gradient-based interior-point method: a non-smooth objective or the
    // metric-based constraints (settling time jumps between samples) break its line search.
    if (!IsSmooth(config.objective)) {
      root.Required("objective")
          .Fail(
              "a smooth objective for the Ipopt backend (feedback_disturbance, "
              "forward_disturbance or tracking_error); use NLopt for " +
              std::string(ToString(config.objective)));
    }
    if (config.formulation != ConstraintFormulation::kSampled) {
      root.Required("formulation").Fail("formulation: sampled with the Ipopt backend");
    }
  }
  return config;
}

}  // namespace frlq
