#include "identify/identification_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <iostream>
#include <optional>
#include <sstream>

#include "core/input_error.h"
#include "core/input_file.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "identify/network_frequency_model.h"
#include "model/mechanical_network.h"
#include "model/parameter_overrides.h"

namespace frlq {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string Number(double value, int precision = 6) {
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

nlohmann::json JsonNumber(double value) {
  // JSON has no infinity/NaN: null stands for "not identifiable / not available".
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

void ParseDataFormat(const YamlView& data, FrequencyDataFormat* format) {
  format->frequency_column = data.GetString("frequency_column", "");
  if (const auto unit = data.Optional("frequency_unit")) {
    format->frequency_unit = unit->AsChoice({"hz", "rad_s"}) == "hz"
                                 ? FrequencyUnit::kHertz
                                 : FrequencyUnit::kRadiansPerSecond;
  }
  if (const auto form = data.Optional("response_form")) {
    const std::string choice = form->AsChoice({"auto", "complex", "magnitude_phase"});
    format->response_form = choice == "auto"      ? ResponseForm::kAuto
                            : choice == "complex" ? ResponseForm::kComplex
                                                  : ResponseForm::kMagnitudePhase;
  }
  format->magnitude_column = data.GetString("magnitude_column", "");
  if (const auto unit = data.Optional("magnitude_unit")) {
    format->magnitude_unit = unit->AsChoice({"db", "absolute"}) == "db" ? MagnitudeUnit::kDecibel
                                                                        : MagnitudeUnit::kAbsolute;
  }
  format->phase_column = data.GetString("phase_column", "");
  if (const auto unit = data.Optional("phase_unit")) {
    format->phase_unit =
        unit->AsChoice({"deg", "rad"}) == "deg" ? PhaseUnit::kDegree : PhaseUnit::kRadian;
  }
  format->real_column = data.GetString("real_column", "");
  format->imag_column = data.GetString("imag_column", "");
  format->weight_column = data.GetString("weight_column", "");
  format->coherence_column = data.GetString("coherence_column", "");
}

void ParseFitOptions(const YamlView& fit, FrequencyFitOptions* options) {
  fit.CheckKeys({"residual", "phase_weight", "loss", "loss_scale", "starts", "start_spread", "seed",
                 "max_iterations", "prior_weight", "relative_singular_value_threshold",
                 "maximum_determined_sd", "minimum_rms_sensitivity", "global_search",
                 "global_scan_factor", "global_scan_step", "global_scan_rounds", "noise_level",
                 "residual_floor", "adequacy_threshold", "local_adequacy_threshold",
                 "adequacy_window", "resonance_test_level", "confirmation_step",
                 "outlier_threshold"});
  if (const auto residual = fit.Optional("residual")) {
    options->residual_type =
        residual->AsChoice({"log_magnitude_phase", "relative_complex"}) == "log_magnitude_phase"
            ? ResidualType::kLogMagnitudePhase
            : ResidualType::kRelativeComplex;
  }
  options->phase_weight = fit.GetPositiveDouble("phase_weight", options->phase_weight);
  if (const auto loss = fit.Optional("loss")) {
    const std::string choice = loss->AsChoice({"none", "huber", "cauchy"});
    options->loss = choice == "none"    ? RobustLoss::kNone
                    : choice == "huber" ? RobustLoss::kHuber
                                        : RobustLoss::kCauchy;
  }
  options->loss_scale = fit.GetPositiveDouble("loss_scale", options->loss_scale);
  options->num_starts = fit.GetInt("starts", options->num_starts);
  if (options->num_starts < 1) fit.Required("starts").Fail("an integer >= 1");
  if (const auto seed = fit.Optional("seed")) {
    const int value = seed->AsInt();
    if (value < 0) seed->Fail("a non-negative integer");
    options->seed = static_cast<std::uint64_t>(value);
  }
  options->start_spread = fit.GetPositiveDouble("start_spread", options->start_spread);
  options->max_iterations = fit.GetInt("max_iterations", options->max_iterations);
  if (options->max_iterations < 1) fit.Required("max_iterations").Fail("an integer >= 1");
  if (const auto v = fit.Optional("prior_weight")) options->prior_weight = v->AsNonNegativeDouble();
  if (const auto v = fit.Optional("relative_singular_value_threshold")) {
    options->relative_singular_value_threshold = v->AsPositiveDouble();
    if (options->relative_singular_value_threshold >= 1.0) v->Fail("a number in (0, 1)");
  }
  options->maximum_determined_sd =
      fit.GetPositiveDouble("maximum_determined_sd", options->maximum_determined_sd);
  if (const auto v = fit.Optional("minimum_rms_sensitivity")) {
    options->minimum_rms_sensitivity = v->AsNonNegativeDouble();
  }
  if (const auto v = fit.Optional("global_search")) {
    options->global_search = v->AsChoice({"coordinate_scan", "none"}) == "none"
                                 ? GlobalSearch::kNone
                                 : GlobalSearch::kCoordinateScan;
  }
  if (const auto v = fit.Optional("global_scan_factor")) {
    options->global_scan_factor = v->AsPositiveDouble();
    if (!(options->global_scan_factor > 1.0)) v->Fail("a number > 1");
  }
  if (const auto v = fit.Optional("global_scan_step")) {
    options->global_scan_step = v->AsNonNegativeDouble();
  }
  if (const auto v = fit.Optional("global_scan_rounds")) {
    options->global_scan_rounds = v->AsInt();
    if (options->global_scan_rounds < 1) v->Fail("an integer >= 1");
  }
  if (const auto v = fit.Optional("noise_level")) options->noise_level = v->AsNonNegativeDouble();
  options->residual_floor = fit.GetPositiveDouble("residual_floor", options->residual_floor);
  if (const auto v = fit.Optional("adequacy_threshold")) {
    options->adequacy_threshold = v->AsNonNegativeDouble();
    if (!(options->adequacy_threshold == 0.0 || options->adequacy_threshold > 1.0)) {
      v->Fail("0 (automatic: 1 + 8/sqrt(points)) or a number > 1");
    }
  }
  if (const auto v = fit.Optional("local_adequacy_threshold")) {
    options->local_adequacy_threshold = v->AsPositiveDouble();
    if (!(options->local_adequacy_threshold > std::max(options->adequacy_threshold, 1.0))) {
      v->Fail("a number > adequacy_threshold (" + Number(options->adequacy_threshold) + ")");
    }
  }
  if (const auto v = fit.Optional("adequacy_window")) {
    options->adequacy_window = v->AsInt();
    if (options->adequacy_window < 3) v->Fail("an integer >= 3");
  }
  if (const auto v = fit.Optional("resonance_test_level")) {
    options->resonance_test_level = v->AsNonNegativeDouble();
    if (!(options->resonance_test_level < 1.0)) v->Fail("0 (off) or a probability in (0, 1)");
  }
  options->confirmation_step =
      fit.GetPositiveDouble("confirmation_step", options->confirmation_step);
  if (const auto v = fit.Optional("outlier_threshold")) {
    options->outlier_threshold = v->AsNonNegativeDouble();
    if (options->outlier_threshold != 0.0 && !(options->outlier_threshold > 2.0)) {
      v->Fail("0 (off) or a number > 2 (robust standard deviations)");
    }
  }
}

// The value of key `name`, or of its deprecated spelling `old_name` with a warning on stderr;
// both given is an error.
std::optional<YamlView> RenamedKey(const YamlView& root, const std::string& name,
                                   const std::string& old_name) {
  const auto current = root.Optional(name);
  const auto old = root.Optional(old_name);
  if (current && old) {
    old->Fail("only one of '" + name + "' and its deprecated spelling '" + old_name + "'");
  }
  if (old) {
    std::cerr << "warning: " << root.file() << ": key '" << old_name
              << "' is deprecated; use '" << name << "'\n";
    return old;
  }
  return current;
}

std::string ScaleName(ParameterScale scale) {
  return scale == ParameterScale::kLog ? "log" : "linear";
}

std::string FormatSummary(const IdentificationConfig& config, const IdentificationOutcome& out,
                          const FrequencyData& data) {
  const FrequencyFitResult& fit = out.fit;
  std::ostringstream s;
  s << "frlq identify: " << config.output_directory << "\n";
  s << "model:   " << config.ModelPath() << " (measured output " << config.output_name << ")\n";
  s << "data:    " << config.data_file << " (" << data.size() << " points, " << fit.band_description
    << ")\n";
  s << "status:  " << ToString(fit.status);
  if (!fit.at_bound_parameters.empty()) {
    s << " (at_bound: [";
    for (std::size_t i = 0; i < fit.at_bound_parameters.size(); ++i) {
      s << (i ? ", " : "") << fit.at_bound_parameters[i];
    }
    s << "])";
  }
  s << "\n";
  s << "  optimizer: " << ToString(fit.summary.termination) << "\n";
  s << "  model:     " << fit.adequacy.description << "\n";
  for (const auto& band : fit.adequacy.bands) s << "    disagree at " << band.description << "\n";
  s << fit.summary.BriefReport() << "\n";
  if (!fit.outliers.empty()) {
    s << "outliers: " << fit.outliers.size()
      << " point(s) rejected after the robust fit and left out of the final fit:";
    for (const PointResidual& r : fit.outliers) {
      s << " " << Number(r.omega_rad_s / kTwoPi, 4) << " Hz (" << Number(r.magnitude_error_db, 3)
        << " dB, " << Number(r.phase_error_deg, 3) << " deg)";
    }
    s << "\n";
  }
  s << "global stage: " << fit.num_scan_rounds << " scan rounds, " << fit.num_cost_evaluations
    << " cost evaluations\n";
  for (const auto& warning : out.warnings) s << "WARNING: " << warning << "\n";
  s << "\nFitted parameters (sd: 1 standard deviation, linearised; rel: sd of ln p)\n";
  // The name column fits the longest name plus a space (a name as long as the old fixed 18
  // characters ran into its value: "torque_per_command1.3").
  int name_width = 18;
  for (const auto& p : fit.parameters) {
    name_width = std::max(name_width, static_cast<int>(p.name.size()) + 2);
  }
  s << std::left << std::setw(name_width) << "name" << std::setw(14) << "value" << std::setw(14) << "sd"
    << std::setw(10) << "rel sd" << std::setw(14) << "initial"
    << "notes\n";
  for (const auto& p : fit.parameters) {
    s << std::left << std::setw(name_width) << p.name << std::setw(14) << Number(p.value, 6)
      << std::setw(14) << (p.identifiable ? Number(p.sd, 3) : "inf") << std::setw(10)
      << (p.identifiable && p.scale == ParameterScale::kLog ? Number(100 * p.theta_sd, 3) + "%"
                                                            : "-")
      << std::setw(14) << Number(p.initial, 6)
      << (p.at_bound ? "AT A BOUND (excluded from the identifiability analysis)"
                     : (p.identifiable ? ""
                        : std::isfinite(p.alternative_value)
                            ? "NOT IDENTIFIABLE from these data: " + Number(p.alternative_value, 6) +
                                  " (another valley of its profile) fits as well within 3 sd"
                            : std::string("NOT IDENTIFIABLE from these data")))
      << "\n";
  }
  s << "\nIdentifiability (singular directions of the weighted Jacobian in theta = ln p):\n";
  for (const auto& d : fit.directions) s << "  - " << d.description << "\n";
  if (!fit.combinations.empty()) {
    s << "Determined combinations of undetermined parameters:\n";
    for (const auto& c : fit.combinations) {
      s << "  - " << c.expression << " = " << Number(c.value, 6) << " (sd " << Number(c.sd, 3)
        << ", " << (c.form == DeterminedCombination::Form::kSum ? "sum" : "product") << ")\n";
    }
  }
  s << "\nFit quality (fitted parameters):\n";
  s << "  RMS error " << Number(fit.rms_magnitude_error_db, 4) << " dB, "
    << Number(fit.rms_phase_error_deg, 4) << " deg; max |error| "
    << Number(fit.max_abs_magnitude_error_db, 4) << " dB, "
    << Number(fit.max_abs_phase_error_deg, 4) << " deg\n";
  s << "  residual variance s^2 = " << Number(fit.residual_variance, 4) << " (" << fit.num_residuals
    << " residuals, " << fit.parameters.size() << " parameters)\n";
  s << "\nCalibrated model written to calibrated_parameters.yaml ("
    << (config.unidentifiable == UnidentifiablePolicy::kInitial
            ? "undetermined directions moved back to the initial values"
            : "fitted values")
    << "):\n";
  for (const auto& [name, value] : out.calibrated)
    s << "  " << name << ": " << Number(value, 8) << "\n";
  s << "  against the data: RMS " << Number(out.calibrated_rms_magnitude_error_db, 4) << " dB, "
    << Number(out.calibrated_rms_phase_error_deg, 4) << " deg; max |error| "
    << Number(out.calibrated_max_abs_magnitude_error_db, 4) << " dB, "
    << Number(out.calibrated_max_abs_phase_error_deg, 4) << " deg\n";
  return s.str();
}

std::string ResidualsCsv(const std::vector<PointResidual>& points) {
  std::ostringstream s;
  s << std::setprecision(10);
  s << "frequency_hz,omega_rad_s,data_magnitude_db,data_phase_deg,model_magnitude_db,"
       "model_phase_deg,magnitude_error_db,phase_error_deg,weight\n";
  for (const auto& p : points) {
    s << p.omega_rad_s / kTwoPi << "," << p.omega_rad_s << "," << p.data_magnitude_db << ","
      << p.data_phase_deg << "," << p.model_magnitude_db << "," << p.model_phase_deg << ","
      << p.magnitude_error_db << "," << p.phase_error_deg << "," << p.weight << "\n";
  }
  return s.str();
}

}  // namespace

std::string IdentificationConfig::ModelPath() const {
  return (std::filesystem::path(problem_directory) / model_file).string();
}

IdentificationConfig ParseIdentificationConfig(const std::string& text, const std::string& label) {
  const YamlView root = YamlView::LoadString(text, label);
  root.CheckKeys({"output_directory", "problem", "model_file", "base_parameters",
                  "measured_output", "data", "free_parameters", "fit", "calibration",
                  // deprecated spellings
                  "run_name", "output", "parameters"});
  IdentificationConfig config;
  config.config_path = label;
  config.config_text = text;
  if (const auto run_name = root.Optional("run_name")) {
    // Old form: output_directory was the parent of <run_name>.
    std::cerr << "warning: " << label
              << ": key 'run_name' is deprecated; use 'output_directory' (the result folder)\n";
    const std::string name = run_name->AsString();
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      run_name->Fail("a plain directory name (no '/')");
    }
    config.output_directory =
        (std::filesystem::path(root.GetString("output_directory", "results")) / name).string();
  } else {
    const YamlView directory = root.Required("output_directory");
    config.output_directory = directory.AsString();
    if (config.output_directory.empty() || config.output_directory == "." ||
        config.output_directory == "/") {
      directory.Fail("a result folder path (e.g. results/identify_my_axis)");
    }
  }
  config.problem_directory = root.Required("problem").AsString();
  config.model_file = root.GetString("model_file", config.model_file);
  config.base_parameters_file = root.GetString("base_parameters", "");
  const auto measured = RenamedKey(root, "measured_output", "output");
  if (!measured) root.Required("measured_output");  // throws naming the missing key
  config.output_name = measured->AsString();

  const YamlView data = root.Required("data");
  data.CheckKeys({"file", "band_hz", "frequency_column", "frequency_unit", "response_form",
                  "magnitude_column", "magnitude_unit", "phase_column", "phase_unit", "real_column",
                  "imag_column", "weight_column", "coherence_column"});
  config.data_file = data.Required("file").AsString();
  ParseDataFormat(data, &config.data_format);
  if (const auto band = data.Optional("band_hz")) {
    const std::vector<double> values = band->AsDoubleVector();
    if (values.size() != 2 || !(values[0] >= 0.0) || !(values[0] < values[1])) {
      band->Fail("[low, high] in Hz with 0 <= low < high");
    }
    config.band_min_hz = values[0];
    config.band_max_hz = values[1];
  }

  const auto free_parameters = RenamedKey(root, "free_parameters", "parameters");
  if (!free_parameters) root.Required("free_parameters");
  const YamlView parameters = *free_parameters;
  for (const auto& [name, spec] : parameters.Entries()) {
    spec.CheckKeys({"initial", "lower", "upper", "scale"});
    FitParameter p;
    p.name = name;
    p.initial = spec.Has("initial") ? spec.Required("initial").AsDouble()
                                    : std::numeric_limits<double>::quiet_NaN();
    p.lower = spec.Required("lower").AsDouble();
    p.upper = spec.Required("upper").AsDouble();
    if (const auto scale = spec.Optional("scale")) {
      p.scale = scale->AsChoice({"log", "linear"}) == "log" ? ParameterScale::kLog
                                                            : ParameterScale::kLinear;
    }
    if (!(p.lower < p.upper))
      spec.Required("upper").Fail("a number > lower (" + Number(p.lower) + ")");
    if (p.scale == ParameterScale::kLog && !(p.lower > 0.0)) {
      spec.Required("lower").Fail("a positive number (log scale)");
    }
    if (std::isfinite(p.initial) && (p.initial < p.lower || p.initial > p.upper)) {
      spec.Required("initial").Fail("a value within [lower, upper]");
    }
    config.parameters.push_back(p);
  }
  if (config.parameters.empty()) parameters.Fail("at least one parameter to fit");

  if (const auto fit = root.Optional("fit")) ParseFitOptions(*fit, &config.fit);
  std::string error;
  if (!config.fit.IsValid(&error)) root.Required("fit").Fail(error);
  if (const auto calibration = root.Optional("calibration")) {
    calibration->CheckKeys({"unidentifiable"});
    if (const auto policy = calibration->Optional("unidentifiable")) {
      config.unidentifiable = policy->AsChoice({"initial", "fitted"}) == "initial"
                                  ? UnidentifiablePolicy::kInitial
                                  : UnidentifiablePolicy::kFitted;
    }
  }
  return config;
}

IdentificationConfig LoadIdentificationConfig(const std::string& path) {
  return ParseIdentificationConfig(ReadInputFile(path, InputFileKind::kConfig), path);
}

IdentificationOutcome RunIdentification(const IdentificationConfig& config,
                                        const std::string& command_line) {
  MechanicalNetwork network = MechanicalNetwork::LoadFile(config.ModelPath());
  Eigen::VectorXd base = network.nominal_parameters();
  if (!config.base_parameters_file.empty()) {
    base = ApplyParameterOverrides(network, config.base_parameters_file);
  }
  // Names in this config are checked here, so that a typo is blamed on the config and its key,
  // not on the model description that lacks the name.
  const auto join = [](const std::vector<std::string>& items) {
    std::string list;
    for (const auto& item : items) list += (list.empty() ? "" : ", ") + item;
    return list;
  };
  const std::vector<std::string> outputs = network.output_names();
  if (std::find(outputs.begin(), outputs.end(), config.output_name) == outputs.end()) {
    throw InputError(config.config_path, "measured_output", config.output_name,
                     "an output of " + config.ModelPath() + " (one of: " + join(outputs) + ")");
  }
  std::vector<std::string> names;
  for (const auto& p : config.parameters) {
    if (!network.HasParameter(p.name)) {
      throw InputError(config.config_path, "free_parameters." + p.name, p.name,
                       "a parameter of " + config.ModelPath() + " (one of: " +
                           join(network.parameter_names()) + ")");
    }
    names.push_back(p.name);
  }
  const NetworkFrequencyModel model(network, names, config.output_name, base);
  std::vector<FitParameter> specs = config.parameters;
  const std::vector<double> base_values = model.BaseFreeValues();
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (std::isnan(specs[i].initial)) specs[i].initial = base_values[i];
    if (specs[i].initial < specs[i].lower || specs[i].initial > specs[i].upper) {
      throw InputError(config.config_path, "parameters." + specs[i].name + ".initial",
                       Number(specs[i].initial),
                       "the model's value within [lower, upper] (or give an initial value)");
    }
  }
  FrequencyData data = ReadFrequencyData(config.data_file, config.data_format);
  data = RestrictToBand(data, kTwoPi * config.band_min_hz, kTwoPi * config.band_max_hz);
  if (data.size() < 2) {
    throw InputError(config.config_path, "data.band_hz", "",
                     "a band containing at least 2 data points of " + config.data_file);
  }

  IdentificationOutcome out;
  out.fit = FitFrequencyResponse(model, data, specs, config.fit);
  const int num_free = static_cast<int>(specs.size());
  std::vector<double> fitted(num_free);
  for (int i = 0; i < num_free; ++i) fitted[i] = out.fit.parameters[i].value;
  // Calibration: with kInitial, the undetermined directions U (unit vectors in theta) are moved
  // back to the initial values, theta_w = theta + U U'(theta_0 - theta): every determined
  // product (orthogonal to U) keeps its fitted value, and each determined sum is restored by
  // scaling its members together. The written model is checked against
  // the data; if it is worse than the fit (a nonlinear combination such as a sum), the fitted
  // values are written instead.
  std::vector<double> written = fitted;
  if (config.unidentifiable == UnidentifiablePolicy::kInitial) {
    Eigen::VectorXd delta(num_free);
    const auto theta_of = [&](int i, double v) {
      return specs[i].scale == ParameterScale::kLog ? std::log(v) : v;
    };
    for (int i = 0; i < num_free; ++i) delta[i] = theta_of(i, specs[i].initial) - theta_of(i, fitted[i]);
    Eigen::VectorXd move = Eigen::VectorXd::Zero(num_free);
    for (const auto& d : out.fit.directions) {
      if (d.determined) continue;
      const Eigen::Map<const Eigen::VectorXd> u(d.direction.data(), num_free);
      move += u * u.dot(delta);
    }
    for (int i = 0; i < num_free; ++i) {
      if (out.fit.parameters[i].at_bound) continue;
      const double t = theta_of(i, fitted[i]) + move[i];
      double v = specs[i].scale == ParameterScale::kLog ? std::exp(t) : t;
      written[i] = std::clamp(v, specs[i].lower, specs[i].upper);
    }
    // The straight move in theta keeps every determined product but not a determined sum (its
    // null set is a curve): the members of each sum are scaled back together to the fitted
    // value, keeping the split the move gave.
    for (const DeterminedCombination& c : out.fit.combinations) {
      if (c.form != DeterminedCombination::Form::kSum) continue;
      std::vector<int> index;
      for (const std::string& name : c.parameters) {
        for (int i = 0; i < num_free; ++i) {
          if (specs[i].name == name) index.push_back(i);
        }
      }
      if (index.size() != c.parameters.size()) continue;
      double sum = 0.0;
      for (std::size_t m = 0; m < index.size(); ++m) sum += c.coefficients[m] * written[index[m]];
      if (!(sum > 0.0) || !(c.value > 0.0)) continue;
      for (int i : index) {
        written[i] = std::clamp(written[i] * c.value / sum, specs[i].lower, specs[i].upper);
      }
    }
  }
  // The fit's points: without the outliers it rejected (the comparison with the fit is on the
  // same points).
  FrequencyData compared = data;
  if (!out.fit.outliers.empty()) {
    FrequencyData kept;
    kept.source_file = data.source_file;
    for (std::size_t k = 0; k < data.size(); ++k) {
      bool rejected = false;
      for (const PointResidual& r : out.fit.outliers) rejected = rejected || r.omega_rad_s == data.omega_rad_s[k];
      if (rejected) continue;
      kept.omega_rad_s.push_back(data.omega_rad_s[k]);
      kept.response.push_back(data.response[k]);
      kept.weights.push_back(data.weights[k]);
      kept.phase_unwrapped_rad.push_back(data.phase_unwrapped_rad[k]);
    }
    compared = kept;
  }
  out.calibrated_points = CompareFrequencyResponse(model, compared, written);
  ResidualStatistics quality = SummarizeResiduals(out.calibrated_points);
  const ResidualStatistics fit_quality = SummarizeResiduals(out.fit.points);
  // "As well as the fit": within 1 % of the fit's RMS errors plus 1e-3 dB / 1e-2 deg.
  if (quality.rms_magnitude_error_db > 1.01 * fit_quality.rms_magnitude_error_db + 1e-3 ||
      quality.rms_phase_error_deg > 1.01 * fit_quality.rms_phase_error_deg + 1e-2) {
    out.warnings.push_back(
        "moving the undetermined directions back to the initial values changed the response "
        "(RMS " + Number(quality.rms_magnitude_error_db, 3) + " dB vs the fit's " +
        Number(fit_quality.rms_magnitude_error_db, 3) +
        " dB); calibrated_parameters.yaml holds the fitted values instead");
    written = fitted;
    out.calibrated_points = out.fit.points;
    quality = fit_quality;
  }
  for (int i = 0; i < num_free; ++i) out.calibrated.emplace_back(out.fit.parameters[i].name, written[i]);
  out.calibrated_rms_magnitude_error_db = quality.rms_magnitude_error_db;
  out.calibrated_rms_phase_error_deg = quality.rms_phase_error_deg;
  out.calibrated_max_abs_magnitude_error_db = quality.max_abs_magnitude_error_db;
  out.calibrated_max_abs_phase_error_deg = quality.max_abs_phase_error_deg;
  // A factor near 2 pi or (2 pi)^2 between a fitted inertia / mass / stiffness and its start
  // suggests Hz given as rad/s (or the reverse) somewhere in the data or the model.
  for (int i = 0; i < num_free; ++i) {
    const ModelParameter& mp = network.parameters()[network.ParameterIndex(specs[i].name)];
    const bool physical = mp.unit.find("kg") != std::string::npos ||
                          mp.unit.find("N/m") != std::string::npos ||
                          mp.unit.find("N*m/rad") != std::string::npos;
    if (!physical || !(fitted[i] > 0.0) || !(specs[i].initial > 0.0)) continue;
    const double factor = std::abs(std::log(fitted[i] / specs[i].initial));
    for (const double suspicious : {kTwoPi, kTwoPi * kTwoPi}) {
      if (std::abs(factor - std::log(suspicious)) < 0.1) {
        out.warnings.push_back(specs[i].name + " (" + mp.unit + ") moved by a factor " +
                               Number(std::exp(factor), 4) + " from its start, near " +
                               (suspicious == kTwoPi ? "2 pi" : "(2 pi)^2") +
                               ": check that frequencies in Hz and rad/s are not confused");
      }
    }
  }

  // ---- Result directory ----
  Provenance provenance = Provenance::Now(command_line, config.config_path, config.config_text);
  provenance.seeds = {config.fit.seed};
  const std::filesystem::path final_path = std::filesystem::path(config.output_directory);
  ResultDirectory directory(final_path);
  out.summary_text = FormatSummary(config, out, data);

  nlohmann::json json;
  // One schema per concept (docs/results.md), as for evaluation, tuning and run results.
  json["schema"] = "frlq.identification_result";
  json["schema_version"] = kIdentificationResultSchemaVersion;
  json["output_directory"] = config.output_directory;
  json["status"] = ToString(out.fit.status);
  json["at_bound"] = out.fit.at_bound_parameters;
  json["converged"] = out.fit.converged();
  json["optimizer_termination"] = ToString(out.fit.summary.termination);
  {
    const ModelAdequacy& a = out.fit.adequacy;
    nlohmann::json bands = nlohmann::json::array();
    for (const auto& band : a.bands) {
      bands.push_back({{"low_hz", band.low_hz},
                       {"high_hz", band.high_hz},
                       {"rms_magnitude_error_db", band.rms_magnitude_error_db},
                       {"rms_phase_error_deg", band.rms_phase_error_deg},
                       {"mean_square_magnitude", band.mean_square_magnitude},
                       {"mean_square_phase", band.mean_square_phase},
                       {"description", band.description}});
    }
    json["model_adequacy"] = {{"adequate", a.adequate},
                              {"noise_estimated", a.noise_estimated},
                              {"noise_level_magnitude", a.noise_level_magnitude},
                              {"noise_level_phase_rad", a.noise_level_phase},
                              {"mean_square", a.mean_square},
                              {"mean_square_limit", a.mean_square_limit},
                              {"worst_window_mean_square", a.worst_window_mean_square},
                              {"worst_window_hz", a.worst_window_hz},
                              {"num_features", a.num_features},
                              {"worst_feature_score", a.worst_feature_score},
                              {"worst_feature_hz", a.worst_feature_hz},
                              {"feature_score_limit", a.feature_score_limit},
                              {"disagreement_bands", bands},
                              {"description", a.description}};
  }
  json["warnings"] = out.warnings;
  json["global_stage"] = {{"scan_rounds", out.fit.num_scan_rounds},
                          {"cost_evaluations", out.fit.num_cost_evaluations}};
  {
    nlohmann::json combinations = nlohmann::json::array();
    for (const auto& c : out.fit.combinations) {
      combinations.push_back(
          {{"form", c.form == DeterminedCombination::Form::kSum ? "sum" : "product"},
           {"parameters", c.parameters},
           {"coefficients", c.coefficients},
           {"expression", c.expression},
           {"value", c.value},
           {"sd", JsonNumber(c.sd)},
           {"sum_cost_change", JsonNumber(c.sum_cost_change)},
           {"product_cost_change", JsonNumber(c.product_cost_change)}});
    }
    json["determined_combinations"] = combinations;
  }
  {
    // The points the fit rejected as outliers (FrequencyFitOptions::outlier_threshold); every
    // other number in this file is of the fit on the remaining points.
    nlohmann::json outliers = nlohmann::json::array();
    for (const PointResidual& r : out.fit.outliers) {
      outliers.push_back({{"frequency_hz", r.omega_rad_s / kTwoPi},
                          {"omega_rad_s", r.omega_rad_s},
                          {"magnitude_error_db", r.magnitude_error_db},
                          {"phase_error_deg", r.phase_error_deg},
                          {"data_magnitude_db", r.data_magnitude_db},
                          {"data_phase_deg", r.data_phase_deg}});
    }
    json["outliers"] = outliers;
  }
  json["model_file"] = config.ModelPath();
  json["base_parameters"] = config.base_parameters_file;
  json["measured_output"] = config.output_name;
  json["data_file"] = config.data_file;
  json["num_points"] = data.size();
  json["band"] = out.fit.band_description;
  nlohmann::json parameters = nlohmann::json::array();
  for (const auto& p : out.fit.parameters) {
    parameters.push_back(
        {{"name", p.name},
         {"value", p.value},
         {"sd", JsonNumber(p.sd)},
         {"relative_sd", JsonNumber(p.scale == ParameterScale::kLog ? p.theta_sd : std::nan(""))},
         {"theta_sd", JsonNumber(p.theta_sd)},
         {"local_theta_sd", JsonNumber(p.local_theta_sd)},
         {"profile_theta_sd", JsonNumber(p.profile_theta_sd)},
         {"alternative_value", JsonNumber(p.alternative_value)},
         {"identifiable", p.identifiable},
         {"at_bound", p.at_bound},
         {"initial", p.initial},
         {"lower", p.lower},
         {"upper", JsonNumber(p.upper)},
         {"scale", ScaleName(p.scale)}});
  }
  json["parameters"] = parameters;
  nlohmann::json correlation = nlohmann::json::array();
  for (const auto& row : out.fit.correlation) {
    nlohmann::json r = nlohmann::json::array();
    for (double v : row) r.push_back(JsonNumber(v));
    correlation.push_back(r);
  }
  json["correlation"] = correlation;
  nlohmann::json directions = nlohmann::json::array();
  for (const auto& d : out.fit.directions) {
    directions.push_back({{"direction", d.direction},
                          {"singular_value", d.singular_value},
                          {"relative_singular_value", d.relative_singular_value},
                          {"sd", JsonNumber(d.sd)},
                          {"rms_sensitivity", d.rms_sensitivity},
                          {"determined", d.determined},
                          {"combination", d.combination},
                          {"description", d.description}});
  }
  json["identifiability"] = directions;
  json["quality"] = {{"rms_magnitude_error_db", out.fit.rms_magnitude_error_db},
                     {"rms_phase_error_deg", out.fit.rms_phase_error_deg},
                     {"max_abs_magnitude_error_db", out.fit.max_abs_magnitude_error_db},
                     {"max_abs_phase_error_deg", out.fit.max_abs_phase_error_deg},
                     {"residual_variance", out.fit.residual_variance},
                     {"num_residuals", out.fit.num_residuals}};
  nlohmann::json calibrated = nlohmann::json::object();
  for (const auto& [name, value] : out.calibrated) calibrated[name] = value;
  json["calibrated_parameters"] = calibrated;
  json["calibrated_quality"] = {
      {"rms_magnitude_error_db", out.calibrated_rms_magnitude_error_db},
      {"rms_phase_error_deg", out.calibrated_rms_phase_error_deg},
      {"max_abs_magnitude_error_db", out.calibrated_max_abs_magnitude_error_db},
      {"max_abs_phase_error_deg", out.calibrated_max_abs_phase_error_deg}};
  const FrequencyFitSummary& summary = out.fit.summary;
  json["summary"] = {{"termination", ToString(summary.termination)},
                     {"message", summary.message},
                     {"num_starts", summary.num_starts},
                     {"best_start", summary.best_start},
                     {"num_converged_starts", summary.num_converged_starts},
                     {"num_iterations", summary.num_iterations},
                     {"initial_cost", summary.initial_cost},
                     {"final_cost", summary.final_cost},
                     {"total_time_s", summary.total_time_s},
                     {"covariance_computed", summary.covariance_computed},
                     {"covariance_message", summary.covariance_message},
                     {"ceres_brief_report", summary.ceres_brief_report},
                     {"ceres_full_report", summary.ceres_full_report}};
  json["provenance"] = provenance.ToJson();

  std::map<std::string, double> overrides(out.calibrated.begin(), out.calibrated.end());
  std::string header = "Calibrated by frlq identify (" + config.config_path + ", status " +
                       ToString(out.fit.status) + ") from " + config.data_file + ".";
  for (const auto& p : out.fit.parameters) {
    if (p.at_bound) {
      header += "\n" + p.name + " is at a bound of its search range.";
    } else if (!p.identifiable) {
      header += "\n" + p.name + " is not identifiable from these data; written " +
                (config.unidentifiable == UnidentifiablePolicy::kInitial
                     ? "moved back towards its initial value along the undetermined directions"
                     : "at its fitted value") +
                " (determined combinations kept).";
    }
  }
  if (!config.base_parameters_file.empty()) {
    header += "\nApplies on top of " + config.base_parameters_file + " (not repeated here).";
  }
  directory.Write("fit.json", json.dump(2) + "\n");
  directory.Write("summary.txt", out.summary_text);
  directory.Write("calibrated_parameters.yaml", FormatParameterOverrides(overrides, header));
  directory.Write("residuals.csv", ResidualsCsv(out.fit.points));
  directory.Write("calibrated_residuals.csv", ResidualsCsv(out.calibrated_points));
  directory.Write("ceres_report.txt", summary.FullReport());
  directory.Write("provenance.json", provenance.ToJson().dump(2) + "\n");
  directory.Commit();
  out.result_directory = final_path.string();
  return out;
}

}  // namespace frlq
