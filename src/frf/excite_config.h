// `frlq excite` configuration and run: design an excitation for a problem's command input and,
// optionally, simulate the logged experiment on the problem's model.
//
//   output_directory: results/excite_axis     # result folder (written atomically)
//   problem: problems/<name>                  # spec.yaml gives the command limit and signals
//   sample_rate_hz: 1000                      # the card's servo rate
//   periods: 8                                # repetitions of one period (>= 1)
//   amplitude_fraction: 0.2                   # peak = fraction x the spec's command_limit_v
//   # or amplitude: 2.0                       # peak in command units (<= command_limit_v)
//   signal:
//     kind: multisine | chirp | prbs
//     period_samples: 4096                    # multisine
//     band_hz: [0.5, 100]                     # multisine, chirp
//     grid: log | linear                      # multisine (default log)
//     points_per_decade: 20                   # log grid
//     line_step: 1                            # linear grid
//     phases: minimized | schroeder | random  # multisine (default minimized)
//     crest_iterations: 100
//     seed: 1                                 # random phases
//     duration_s: 10                          # chirp: one sweep
//     sweep: log | linear                     # chirp
//     register_bits: 10                       # prbs
//     samples_per_bit: 1                      # prbs
//   simulate:                                 # optional: the simulated experiment (log.csv)
//     parameters_file: path.yaml              # optional overrides of the problem's model
//     parameter_values: {name: value}         # optional, applied after the file
//     loop: closed | open                     # default closed
//     pd: {kp_per_m: 20, kd_per_m_s: 0.01}    # closed loop (fed back: spec signals)
//     logged_outputs: [a_m, b_m_s]            # default: the spec's position and velocity outputs
//     sensor_noise_sd: {a_m: 1e-6}            # per logged output (units of the output)
//     quantization: {a_m: 2.8e-5}             # per logged output (e.g. one encoder count)
//     command_quantization: 0.0               # DAC step, command units
//     initial_state: rest | periodic_steady_state   # default rest (frf/experiment.h)
//     seed: 1
//
// Files written: excitation.csv (one sample per line, command units, no header: what a card
// plays), excitation.json (frlq.excitation v1), and with `simulate`: log.csv (time_s, excitation,
// command, logged outputs; header line) and experiment.json; provenance.json.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "frf/excitation.h"

namespace frlq::frf {

struct SimulateConfig {
  std::string parameters_file;
  std::map<std::string, double> parameter_values;
  bool closed_loop = true;
  double kp_per_m = 0.0;
  double kd_per_m_s = 0.0;
  std::vector<std::string> logged_outputs;  ///< empty: spec position and velocity outputs
  std::map<std::string, double> sensor_noise_sd;
  std::map<std::string, double> quantization;
  double command_quantization = 0.0;
  bool periodic_steady_state = false;
  std::uint64_t seed = 1;
};

struct ExciteConfig {
  std::string config_path;
  std::string config_text;
  std::string output_directory;
  std::string problem_directory;
  double sample_rate_hz = 1000.0;
  int periods = 1;
  std::optional<double> amplitude;           ///< absolute peak
  std::optional<double> amplitude_fraction;  ///< of the command limit
  std::string kind;                          ///< multisine | chirp | prbs
  MultisineOptions multisine;
  ChirpOptions chirp;
  PrbsOptions prbs;
  std::optional<SimulateConfig> simulate;
};

/// Parses and validates (InputError naming file, key, value, expectation on any problem).
ExciteConfig LoadExciteConfig(const std::string& path);
ExciteConfig ParseExciteConfig(const std::string& text, const std::string& label);

struct ExciteOutcome {
  Excitation excitation;
  bool simulated = false;
  long saturated_samples = 0;
  double max_abs_command = 0.0;
  std::string result_directory;
  std::string summary_text;
};

/// Loads the problem, designs the excitation (amplitude checked against the spec's command
/// limit: InputError naming `amplitude` / `amplitude_fraction`), simulates when configured and
/// writes the result folder atomically (ResultDirectory). A simulated command that saturated is
/// reported (saturated_samples > 0), not hidden.
ExciteOutcome RunExcite(const ExciteConfig& config, const std::string& command_line);

}  // namespace frlq::frf
