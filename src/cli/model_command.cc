// `frlq model <problem_dir | model.yaml>`: a control engineer's summary of a problem's truth
// model or of a bare model file (states, parameters, element values, modes, low-frequency gain;
// for a problem also against its design models, and its spec), and optionally its frequency
// response as CSV.
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <sstream>

#include "cli/commands.h"
#include "core/count_limits.h"
#include "core/input_error.h"
#include "core/result_directory.h"
#include "linear/frequency_response.h"
#include "model/modes.h"
#include "model/parameter_overrides.h"
#include "model/problem.h"

namespace frlq::cli {
namespace {

// First line of a --bode CSV; an existing --bode file is replaced only when it starts with it.
constexpr const char* kBodeHeader = "frequency_hz,omega_rad_s,magnitude_db,phase_deg,real,imag\n";

struct ModelCommandOptions {
  std::string problem_directory;
  std::string parameters_path;
  std::string bode_path;
  bool bode_given = false;  ///< --bode on the command line (even with an empty path)
  std::string output;  ///< empty = the spec's performance output (spec.yaml signals)
  double from_hz = 0.01;
  double to_hz = 1000.0;
  int points = 400;
  bool quiet = false;  ///< --quiet: accepted, model prints nothing on stderr anyway
};

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// Unit from the naming convention of state names ("..._m_s" -> m/s).
std::string UnitOfStateName(const std::string& name) {
  auto ends_with = [&name](const std::string& suffix) {
    return name.size() >= suffix.size() &&
           name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with("_m_s")) return "m/s";
  if (ends_with("_rad_s")) return "rad/s";
  if (ends_with("_rad")) return "rad";
  if (ends_with("_m")) return "m";
  if (ends_with("_a")) return "A";
  return "";
}

std::string DescribeSecondOrderDesign(const StateSpace& design) {
  // For the [0 1; 0 -a], [0; b] form print b/(s(s+a)).
  if (design.num_states() == 2 && design.A(0, 0) == 0.0 && design.A(0, 1) == 1.0 &&
      design.A(1, 0) == 0.0 && design.B(0, 0) == 0.0 && design.C(0, 0) == 1.0 &&
      design.C(0, 1) == 0.0) {
    return Format("%.6g", design.B(1, 0)) + "/(s(s + " + Format("%.6g", -design.A(1, 1)) + "))";
  }
  return std::to_string(design.num_states()) + "-state model";
}

int RunModelCommand(const ModelCommandOptions& options) {
  if (!(options.from_hz > 0.0) || !(options.to_hz > options.from_hz) ||
      !std::isfinite(options.to_hz)) {
    throw InputError("", "--from-hz/--to-hz",
                     Format("%g", options.from_hz) + ".." + Format("%g", options.to_hz),
                     "0 < from-hz < to-hz");
  }
  if (options.points < 2 || options.points > kMaxFrequencyPoints) {
    throw InputError("", "--points", std::to_string(options.points),
                     "an integer in [2, " + std::to_string(kMaxFrequencyPoints) + "]");
  }
  // Refuse a bad --bode path (a folder, README.md, ...) and lock it before any computation.
  OutputLock bode_lock;
  if (!options.bode_path.empty() || options.bode_given) {
    bode_lock = ReserveResultFile(options.bode_path, {"command line", "--bode"}, kBodeHeader);
  }
  // A bare model file (docs/model_format.md) is summarized alone; a problem directory adds its
  // design models and spec.
  std::error_code error;  // error_code overload: a refused name falls to LoadProblem's message
  const bool bare_model = std::filesystem::is_regular_file(options.problem_directory, error);
  Problem problem;
  if (bare_model) {
    problem.truth = MechanicalNetwork::LoadFile(options.problem_directory);
    if (!options.parameters_path.empty()) {
      ApplyParameterOverridesInPlace(problem.truth, options.parameters_path);
    }
  } else {
    problem = LoadProblem(options.problem_directory, options.parameters_path);
  }
  const MechanicalNetwork& network = problem.truth;
  const Eigen::VectorXd p = network.nominal_parameters();
  const StateSpace system = network.AssembleStateSpace(p);
  const SecondOrderModel<double> model = network.AssembleSecondOrder<double>(p);
  const std::vector<std::string> model_outputs = network.output_names();
  const std::string output_name =
      !options.output.empty() ? options.output
      : bare_model            ? (model_outputs.empty() ? std::string() : model_outputs.front())
                              : problem.spec.signals.performance_output;
  Eigen::Index output = -1;
  for (Eigen::Index k = 0; k < system.num_outputs(); ++k) {
    if (system.output_names[static_cast<std::size_t>(k)] == output_name) output = k;
  }
  if (output < 0) {
    std::string list;
    for (const auto& n : system.output_names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(network.file(), "--output", output_name,
                     "an output of the model (one of: " + list + ")");
  }

  std::ostringstream out;
  char line[512];
  if (bare_model) {
    out << "Model " << options.problem_directory << " (a bare model file: no design models, no spec)\n";
  } else {
    out << "Problem " << problem.directory << "\n";
  }
  out << "  truth model: " << network.file() << " (" << network.name() << "), "
      << system.num_states() << " states, " << system.num_inputs() << " input, "
      << system.num_outputs() << " outputs\n";
  if (!options.parameters_path.empty()) {
    out << "  parameter overrides: " << options.parameters_path << "\n";
  }

  out << "\nStates (order of the state vector):\n";
  for (Eigen::Index k = 0; k < system.num_states(); ++k) {
    const std::string& name = system.state_names[static_cast<std::size_t>(k)];
    std::snprintf(line, sizeof(line), "  %2d  %-26s %-6s\n", static_cast<int>(k + 1), name.c_str(),
                  UnitOfStateName(name).c_str());
    out << line;
  }
  out << "Input: " << system.input_names.front()
      << (network.has_motor() ? " (armature volts = amplifier_gain * command)" : " (force/torque)")
      << "\nOutputs:\n";
  for (const auto& o : network.outputs()) {
    std::snprintf(line, sizeof(line), "  %-24s %-5s %s\n", o.name.c_str(), o.unit.c_str(),
                  o.description.c_str());
    out << line;
  }

  out << "\nParameters:\n";
  const Eigen::VectorXd file_values =
      MechanicalNetwork::LoadFile(network.file()).nominal_parameters();
  for (std::size_t k = 0; k < network.parameters().size(); ++k) {
    const ModelParameter& parameter = network.parameters()[k];
    const bool overridden = file_values[static_cast<Eigen::Index>(k)] != parameter.value;
    std::snprintf(line, sizeof(line), "  %-18s %12.6g %-10s %s%s\n", parameter.name.c_str(),
                  parameter.value, parameter.unit.c_str(), overridden ? "[override] " : "",
                  parameter.description.c_str());
    out << line;
  }
  out << "\nElements at these parameters:\n";
  for (const auto& element : network.ElementValues(p)) {
    std::snprintf(line, sizeof(line), "  %-8s %-30s %12.6g %s\n", element.kind.c_str(),
                  element.name.c_str(), element.value, element.unit.c_str());
    out << line;
  }

  std::vector<std::string> groups;
  for (const auto& c : network.coordinates()) groups.push_back(c.group);
  out << "\nModes:\n" << AnalyzeModes(model, groups).FullReport();

  out << "\nLow-frequency gain of " << output_name << " / " << system.input_names.front()
      << ":\n";
  const LowFrequencyGain gain = ComputeLowFrequencyGain(system, output);
  out << "  truth model: " << gain.message << "\n";
  for (const auto& [name, design] : problem.design_models) {
    const LowFrequencyGain design_gain = ComputeLowFrequencyGain(design, 0);
    out << "  design model '" << name << "'"
        << (name == problem.default_design_model ? " (default)" : "") << ": "
        << DescribeSecondOrderDesign(design)
        << ", K_v = " << Format("%.6g", design_gain.velocity_constant);
    if (gain.status == LowFrequencyGainStatus::kOk && gain.velocity_constant != 0.0) {
      out << " = " << Format("%.4g", design_gain.velocity_constant / gain.velocity_constant)
          << " x truth";
    }
    out << "\n";
  }

  if (!bare_model) out << "\nDesign models:\n";
  for (const auto& [name, design] : problem.design_models) {
    const auto description = problem.design_model_descriptions.find(name);
    out << "  " << name << (name == problem.default_design_model ? " (default)" : "") << ": "
        << (description != problem.design_model_descriptions.end() ? description->second : "")
        << "\n";
    Eigen::IOFormat format(Eigen::StreamPrecision, 0, ", ", "; ", "", "", "[", "]");
    out << "    A = " << design.A.format(format) << "  B = " << design.B.format(format)
        << "  C = " << design.C.format(format) << "\n";
  }
  const Spec& spec = problem.spec;
  if (!bare_model) out << "\nSpec: travel " << spec.travel_m << " m, settle within " << spec.settling_time_s
      << " s into +/- " << spec.settling_band_m
      << " m, overshoot <= " << 100.0 * spec.overshoot_fraction_max
      << " %, steady-state error <= " << spec.steady_state_error_max_m << " m, command limit "
      << (spec.command_limit_v ? Format("%g", *spec.command_limit_v) : std::string("none")) << ", "
      << spec.counts_per_metre << " counts/m\n";
  std::cout << out.str();

  if (!options.bode_path.empty()) {
    const Eigen::VectorXd hz = LogSpace(options.from_hz, options.to_hz, options.points);
    const Eigen::VectorXd omega = 2.0 * std::numbers::pi * hz;
    const Eigen::VectorXcd response = FrequencyResponse(system, omega, output, 0);
    const BodeData bode = Bode(system, omega, output, 0);
    std::ostringstream csv;
    csv << kBodeHeader;
    for (Eigen::Index k = 0; k < hz.size(); ++k) {
      char row[256];
      std::snprintf(row, sizeof(row), "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", hz[k], omega[k],
                    bode.magnitude_db[k], bode.phase_deg[k], response[k].real(),
                    response[k].imag());
      csv << row;
    }
    WriteFileAtomically(options.bode_path, csv.str());
    std::cout << "\nWrote the frequency response of " << output_name << " (" << options.points
              << " points, " << options.from_hz << ".." << options.to_hz << " Hz) to "
              << options.bode_path << "\n";
  }
  return kExitOk;
}

}  // namespace

void AddModelCommand(CLI::App& root, std::vector<Command>& commands) {
  auto options = std::make_shared<ModelCommandOptions>();
  CLI::App* app = root.add_subcommand(
      "model", "Summarize a problem's truth model: states, parameters, modes, low-frequency gain");
  app->add_option("problem_dir", options->problem_directory,
                  "problem directory (model.yaml, design_model.yaml, spec.yaml), or a bare "
                  "model file (docs/model_format.md)")
      ->required();
  app->add_option("--parameters", options->parameters_path,
                  "parameter override file (YAML: parameters: {name: value})");
  CLI::Option* bode = app->add_option("--bode", options->bode_path,
                  "write the frequency response to this CSV (frequency_hz, omega_rad_s, "
                  "magnitude_db, phase_deg, real, imag)");
  app->add_option("--output", options->output,
                  "model output for --bode and the gain (default: the spec's performance output)")
      ->capture_default_str();
  app->add_option("--from-hz", options->from_hz, "lowest frequency of --bode, Hz")
      ->capture_default_str();
  app->add_option("--to-hz", options->to_hz, "highest frequency of --bode, Hz")
      ->capture_default_str();
  app->add_option("--points", options->points, "number of log-spaced points of --bode")
      ->capture_default_str();
  // Accepted by every command (issue 13): model is instantaneous and prints nothing on stderr.
  app->add_flag("--quiet", options->quiet, "nothing on stderr unless an error (model has no progress)");
  commands.push_back({app, [options, bode] {
                        options->bode_given = bode->count() > 0;
                        return RunModelCommand(*options);
                      }});
}

}  // namespace frlq::cli
