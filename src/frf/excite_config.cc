#include "frf/excite_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "core/input_error.h"
#include "core/input_file.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "frf/experiment.h"
#include "model/parameter_overrides.h"
#include "model/problem.h"

namespace frlq::frf {
namespace {

std::string Number(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

// [lower, upper] Hz from a two-element list at `view`.
std::pair<double, double> Band(const YamlView& view) {
  const std::vector<double> band = view.AsDoubleVector();
  if (band.size() != 2 || !(band[0] > 0.0) || !(band[1] > band[0])) {
    view.Fail("[lower, upper] in Hz with 0 < lower < upper");
  }
  return {band[0], band[1]};
}

template <typename Options>
void CheckOptions(const Options& options, const YamlView& signal) {
  std::string error;
  if (!options.IsValid(&error)) signal.Fail("valid signal settings (" + error + ")");
}

SimulateConfig ParseSimulate(const YamlView& s) {
  s.CheckKeys({"parameters_file", "parameter_values", "loop", "pd", "logged_outputs",
               "sensor_noise_sd", "quantization", "command_quantization", "seed", "initial_state"});
  SimulateConfig c;
  c.parameters_file = s.GetString("parameters_file", "");
  if (const auto values = s.Optional("parameter_values")) {
    for (const auto& [name, value] : values->Entries()) c.parameter_values[name] = value.AsDouble();
  }
  if (const auto loop = s.Optional("loop")) c.closed_loop = loop->AsChoice({"closed", "open"}) == "closed";
  if (c.closed_loop) {
    const YamlView pd = s.Required("pd");
    pd.CheckKeys({"kp_per_m", "kd_per_m_s"});
    c.kp_per_m = pd.Required("kp_per_m").AsPositiveDouble();
    c.kd_per_m_s = pd.Required("kd_per_m_s").AsNonNegativeDouble();
  } else if (s.Has("pd")) {
    s.Required("pd").Fail("no pd for loop: open");
  }
  if (const auto outputs = s.Optional("logged_outputs")) {
    for (const auto& e : outputs->Elements()) c.logged_outputs.push_back(e.AsString());
    if (c.logged_outputs.empty()) outputs->Fail("a non-empty list of model outputs");
  }
  if (const auto noise = s.Optional("sensor_noise_sd")) {
    for (const auto& [name, value] : noise->Entries()) c.sensor_noise_sd[name] = value.AsNonNegativeDouble();
  }
  if (const auto q = s.Optional("quantization")) {
    for (const auto& [name, value] : q->Entries()) c.quantization[name] = value.AsNonNegativeDouble();
  }
  if (const auto q = s.Optional("command_quantization")) c.command_quantization = q->AsNonNegativeDouble();
  if (const auto initial = s.Optional("initial_state")) {
    c.periodic_steady_state = initial->AsChoice({"rest", "periodic_steady_state"}) == "periodic_steady_state";
  }
  if (const auto seed = s.Optional("seed")) {
    const int v = seed->AsInt();
    if (v < 0) seed->Fail("a seed >= 0");
    c.seed = static_cast<std::uint64_t>(v);
  }
  return c;
}

}  // namespace

ExciteConfig ParseExciteConfig(const std::string& text, const std::string& label) {
  const YamlView root = YamlView::LoadString(text, label);
  if (!root.IsMap()) root.Fail("a map of excite settings");
  root.CheckKeys({"output_directory", "problem", "sample_rate_hz", "periods", "amplitude",
                  "amplitude_fraction", "signal", "simulate"});
  ExciteConfig c;
  c.config_path = label;
  c.config_text = text;
  c.output_directory = root.Required("output_directory").AsString();
  if (c.output_directory.empty()) root.Required("output_directory").Fail("a folder path");
  c.problem_directory = root.Required("problem").AsString();
  c.sample_rate_hz = root.Required("sample_rate_hz").AsPositiveDouble();
  if (const auto periods = root.Optional("periods")) {
    c.periods = periods->AsInt();
    if (c.periods < 1 || c.periods > 100000) periods->Fail("a whole number of periods in [1, 100000]");
  }
  const auto amplitude = root.Optional("amplitude");
  const auto fraction = root.Optional("amplitude_fraction");
  if (amplitude && fraction) fraction->Fail("only one of amplitude and amplitude_fraction");
  if (!amplitude && !fraction) root.Fail("amplitude (peak, command units) or amplitude_fraction");
  if (amplitude) c.amplitude = amplitude->AsPositiveDouble();
  if (fraction) {
    c.amplitude_fraction = fraction->AsPositiveDouble();
    if (*c.amplitude_fraction > 1.0) fraction->Fail("a fraction of the command limit in (0, 1]");
  }

  const YamlView signal = root.Required("signal");
  // Every signal key is known to the loader; a key of another kind is refused below by name.
  signal.CheckKeys({"kind", "period_samples", "band_hz", "grid", "points_per_decade", "line_step",
                    "phases", "crest_iterations", "seed", "duration_s", "sweep", "register_bits",
                    "samples_per_bit"});
  const YamlView kind = signal.Required("kind");
  c.kind = kind.AsChoice({"multisine", "chirp", "prbs"});
  const auto refuse_others = [&](std::initializer_list<const char*> own) {
    for (const char* key : {"period_samples", "band_hz", "grid", "points_per_decade", "line_step",
                            "phases", "crest_iterations", "seed", "duration_s", "sweep",
                            "register_bits", "samples_per_bit"}) {
      if (std::find_if(own.begin(), own.end(), [&](const char* k) { return std::string(k) == key; }) != own.end()) continue;
      if (const auto present = signal.Optional(key)) present->Fail("no '" + std::string(key) + "' for kind " + c.kind);
    }
  };
  if (c.kind == "multisine") {
    refuse_others({"period_samples", "band_hz", "grid", "points_per_decade", "line_step", "phases",
                   "crest_iterations", "seed"});
    MultisineOptions& m = c.multisine;
    m.sample_rate_hz = c.sample_rate_hz;
    const YamlView n = signal.Required("period_samples");
    m.period_samples = n.AsInt();
    if (m.period_samples < 8 || m.period_samples > (1 << 22)) n.Fail("a period of 8 to 4194304 samples");
    const YamlView band = signal.Required("band_hz");
    std::tie(m.band_min_hz, m.band_max_hz) = Band(band);
    if (const auto grid = signal.Optional("grid")) {
      m.grid = grid->AsChoice({"log", "linear"}) == "log" ? FrequencyGrid::kLogarithmic : FrequencyGrid::kLinear;
    }
    m.points_per_decade = signal.GetInt("points_per_decade", m.points_per_decade);
    m.line_step = signal.GetInt("line_step", m.line_step);
    if (const auto phases = signal.Optional("phases")) {
      const std::string p = phases->AsChoice({"minimized", "schroeder", "random"});
      m.phases = p == "minimized"   ? MultisinePhases::kMinimizedCrest
                 : p == "schroeder" ? MultisinePhases::kSchroeder
                                    : MultisinePhases::kRandom;
    }
    m.crest_iterations = signal.GetInt("crest_iterations", m.crest_iterations);
    const int seed = signal.GetInt("seed", 1);
    if (seed < 0) signal.Required("seed").Fail("a seed >= 0");
    m.seed = static_cast<std::uint64_t>(seed);
    CheckOptions(m, signal);
    if (MultisineBins(m).empty()) band.Fail("a band that holds at least one DFT bin (fs / period_samples apart)");
  } else if (c.kind == "chirp") {
    refuse_others({"band_hz", "duration_s", "sweep"});
    ChirpOptions& ch = c.chirp;
    ch.sample_rate_hz = c.sample_rate_hz;
    std::tie(ch.start_hz, ch.stop_hz) = Band(signal.Required("band_hz"));
    ch.duration_s = signal.Required("duration_s").AsPositiveDouble();
    if (const auto sweep = signal.Optional("sweep")) {
      ch.sweep = sweep->AsChoice({"log", "linear"}) == "log" ? ChirpSweep::kLogarithmic : ChirpSweep::kLinear;
    }
    CheckOptions(ch, signal);
  } else {
    refuse_others({"register_bits", "samples_per_bit"});
    PrbsOptions& p = c.prbs;
    p.sample_rate_hz = c.sample_rate_hz;
    p.register_bits = signal.GetInt("register_bits", p.register_bits);
    p.samples_per_bit = signal.GetInt("samples_per_bit", p.samples_per_bit);
    CheckOptions(p, signal);
  }
  if (const auto simulate = root.Optional("simulate")) c.simulate = ParseSimulate(*simulate);
  return c;
}

ExciteConfig LoadExciteConfig(const std::string& path) {
  return ParseExciteConfig(ReadInputFile(path, InputFileKind::kConfig), path);
}

ExciteOutcome RunExcite(const ExciteConfig& config, const std::string& command_line) {
  Problem problem = LoadProblem(config.problem_directory);
  const std::optional<double> limit = problem.spec.command_limit_v;
  double peak = 0.0;
  if (config.amplitude_fraction) {
    if (!limit) {
      throw InputError(config.config_path, "amplitude_fraction", Number(*config.amplitude_fraction),
                       "a spec with command_limit_v (" + config.problem_directory +
                           "/spec.yaml has none); give amplitude instead");
    }
    peak = *config.amplitude_fraction * *limit;
  } else {
    peak = *config.amplitude;
    if (limit && peak > *limit) {
      throw InputError(config.config_path, "amplitude", Number(peak),
                       "a peak within the spec's command limit " + Number(*limit) + " (" +
                           config.problem_directory + "/spec.yaml command_limit_v)");
    }
  }
  ExciteOutcome out;
  if (config.kind == "multisine") {
    out.excitation = MakeMultisine(config.multisine, peak, config.periods);
  } else if (config.kind == "chirp") {
    out.excitation = MakeChirp(config.chirp, peak, config.periods);
  } else {
    out.excitation = MakePrbs(config.prbs, peak, config.periods);
  }
  const Excitation& e = out.excitation;
  if (e.samples.size() > 2'000'000) {
    throw InputError(config.config_path, "periods", std::to_string(config.periods),
                     "at most 2,000,000 samples in all (got " + std::to_string(e.samples.size()) + ")");
  }

  std::string log_csv;
  nlohmann::json experiment;
  if (config.simulate) {
    const SimulateConfig& s = *config.simulate;
    const std::string where = config.config_path;
    MechanicalNetwork& network = problem.truth;
    if (!s.parameters_file.empty()) ApplyParameterOverridesInPlace(network, s.parameters_file);
    for (const auto& [name, value] : s.parameter_values) {
      if (!network.HasParameter(name)) {
        throw InputError(where, "simulate.parameter_values." + name, name, "a parameter of the problem's model");
      }
    }
    Eigen::VectorXd p = ApplyParameterOverrides(network, s.parameter_values, network.nominal_parameters(),
                                                where + " (simulate.parameter_values)");
    const StateSpace plant = network.AssembleStateSpace(p);
    const ProblemSignals& signals = problem.spec.signals;
    const auto output_index = [&](const std::string& name, const std::string& key) {
      for (Eigen::Index j = 0; j < plant.num_outputs(); ++j) {
        if (plant.output_names[j] == name) return j;
      }
      std::string list;
      for (const auto& n : plant.output_names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(where, key, name, "an output of the problem's model (one of: " + list + ")");
    };
    ExperimentOptions o;
    o.sample_rate_hz = config.sample_rate_hz;
    o.input = 0;
    bool found_input = false;
    for (Eigen::Index i = 0; i < plant.num_inputs(); ++i) {
      if (plant.input_names[i] == signals.command_input) {
        o.input = i;
        found_input = true;
      }
    }
    if (!found_input) {
      throw InputError(config.problem_directory + "/spec.yaml", "signals.command_input",
                       signals.command_input, "an input of the problem's model");
    }
    std::vector<std::string> logged = s.logged_outputs;
    if (logged.empty()) logged = {signals.position_output, signals.velocity_output};
    for (const std::string& name : logged) o.logged_outputs.push_back(output_index(name, "simulate.logged_outputs"));
    for (const auto& [name, sd] : s.sensor_noise_sd) (void)output_index(name, "simulate.sensor_noise_sd." + name);
    for (const auto& [name, q] : s.quantization) (void)output_index(name, "simulate.quantization." + name);
    for (const std::string& name : logged) {
      const auto noise = s.sensor_noise_sd.find(name);
      const auto q = s.quantization.find(name);
      o.noise_sd.push_back(noise == s.sensor_noise_sd.end() ? 0.0 : noise->second);
      o.quantization_step.push_back(q == s.quantization.end() ? 0.0 : q->second);
    }
    for (const auto& name : s.sensor_noise_sd) {
      if (std::find(logged.begin(), logged.end(), name.first) == logged.end()) {
        throw InputError(where, "simulate.sensor_noise_sd." + name.first, name.first, "one of simulate.logged_outputs");
      }
    }
    for (const auto& name : s.quantization) {
      if (std::find(logged.begin(), logged.end(), name.first) == logged.end()) {
        throw InputError(where, "simulate.quantization." + name.first, name.first, "one of simulate.logged_outputs");
      }
    }
    o.closed_loop = s.closed_loop;
    if (o.closed_loop) {
      const auto position = std::find(logged.begin(), logged.end(), signals.position_output);
      const auto velocity = std::find(logged.begin(), logged.end(), signals.velocity_output);
      if (position == logged.end() || velocity == logged.end()) {
        throw InputError(where, "simulate.logged_outputs", "",
                         "the fed-back outputs " + signals.position_output + " and " +
                             signals.velocity_output + " (spec signals) among the logged outputs");
      }
      o.position_log_index = static_cast<int>(position - logged.begin());
      o.velocity_log_index = static_cast<int>(velocity - logged.begin());
      o.kp_per_m = s.kp_per_m;
      o.kd_per_m_s = s.kd_per_m_s;
    }
    if (limit) o.command_limit = *limit;
    o.command_quantization = s.command_quantization;
    o.seed = s.seed;
    if (s.periodic_steady_state) {
      o.steady_state_period_samples = e.period_samples;
      if (!PeriodicSteadyStateExists(plant, o, e.period_samples)) {
        throw InputError(where, "simulate.initial_state", "periodic_steady_state",
                         "a loop with a periodic steady state (this one has a free integrator or a "
                         "mode whose period divides the excitation's; use rest, or close the loop)");
      }
    }
    const double radius = ClosedLoopSpectralRadius(plant, o);
    if (o.closed_loop && !(radius < 1.0)) {
      throw InputError(where, "simulate.pd", "kp_per_m " + Number(s.kp_per_m) + ", kd_per_m_s " + Number(s.kd_per_m_s),
                       "gains that stabilise the sampled loop (spectral radius " + Number(radius) + " >= 1)");
    }
    const ExperimentLog log = SimulateExperiment(plant, e.samples, o);
    out.simulated = true;
    out.saturated_samples = log.saturated_samples;
    out.max_abs_command = log.command.cwiseAbs().maxCoeff();
    std::ostringstream csv;
    csv << std::setprecision(12) << "time_s,excitation,command";
    for (const auto& name : logged) csv << "," << name;
    csv << "\n";
    for (Eigen::Index k = 0; k < log.time_s.size(); ++k) {
      csv << log.time_s[k] << "," << log.excitation[k] << "," << log.command[k];
      for (Eigen::Index j = 0; j < log.outputs.cols(); ++j) csv << "," << log.outputs(k, j);
      csv << "\n";
    }
    log_csv = csv.str();
    experiment["schema"] = "frlq.simulated_experiment";
    experiment["schema_version"] = 1;
    experiment["status"] = log.saturated_samples > 0 ? "saturated" : "ok";
    experiment["loop"] = o.closed_loop ? "closed" : "open";
    if (o.closed_loop) experiment["pd"] = {{"kp_per_m", o.kp_per_m}, {"kd_per_m_s", o.kd_per_m_s}};
    experiment["injection"] = "command";
    experiment["command_input"] = signals.command_input;
    experiment["logged_outputs"] = logged;
    experiment["sensor_noise_sd"] = o.noise_sd;
    experiment["quantization"] = o.quantization_step;
    experiment["command_quantization"] = o.command_quantization;
    experiment["seed"] = o.seed;
    experiment["initial_state"] = s.periodic_steady_state ? "periodic_steady_state" : "rest";
    experiment["spectral_radius"] = log.spectral_radius;
    experiment["saturated_samples"] = log.saturated_samples;
    experiment["max_abs_command"] = out.max_abs_command;
    if (limit) experiment["command_limit_v"] = *limit;
    nlohmann::json params;
    for (std::size_t i = 0; i < network.parameters().size(); ++i) params[network.parameters()[i].name] = p[i];
    experiment["model_parameters"] = params;
  }

  // ---- Result directory ----
  std::ostringstream samples;
  samples << std::setprecision(12);
  for (Eigen::Index k = 0; k < e.samples.size(); ++k) samples << e.samples[k] << "\n";
  nlohmann::json description = e.ToJson();
  description["command_limit_v"] = limit ? nlohmann::json(*limit) : nlohmann::json(nullptr);
  description["problem"] = config.problem_directory;
  Provenance provenance = Provenance::Now(command_line, config.config_path, config.config_text);
  if (config.kind == "multisine") provenance.seeds.push_back(config.multisine.seed);
  if (config.simulate) provenance.seeds.push_back(config.simulate->seed);
  description["provenance"] = provenance.ToJson();
  std::ostringstream summary;
  summary << e.kind << ": " << e.samples.size() << " samples at " << e.sample_rate_hz << " Hz ("
          << e.periods << " periods of " << e.period_samples << "), peak " << e.peak << ", rms "
          << e.rms << ", crest factor " << e.crest_factor();
  if (!e.excited_bins.empty()) summary << ", " << e.excited_bins.size() << " excited lines";
  summary << "\n";
  if (out.simulated) {
    summary << "simulated " << (config.simulate->closed_loop ? "closed" : "open")
            << "-loop experiment: max |command| " << out.max_abs_command;
    if (out.saturated_samples > 0) summary << ", SATURATED on " << out.saturated_samples << " samples";
    summary << "\n";
  }
  out.summary_text = summary.str();
  ResultDirectory directory(std::filesystem::path(config.output_directory),
                            {config.config_path, "output_directory"});
  directory.Write("excitation.csv", samples.str());
  directory.Write("excitation.json", description.dump(2) + "\n");
  if (out.simulated) {
    directory.Write("log.csv", log_csv);
    experiment["provenance"] = provenance.ToJson();
    directory.Write("experiment.json", experiment.dump(2) + "\n");
  }
  directory.Write("summary.txt", out.summary_text);
  directory.Write("provenance.json", provenance.ToJson().dump(2) + "\n");
  directory.Commit();
  out.result_directory = config.output_directory;
  return out;
}

}  // namespace frlq::frf
