// `frlq frf` configuration and run: estimate a frequency response from logged time series and
// write it in the CSV form `frlq identify` reads.
//
//   output_directory: results/frf_axis      # result folder (written atomically)
//   logs: [results/excite_axis/log.csv]     # one or more logs (experiments), averaged
//   sample_rate_hz: 1000                    # optional: default from the time column
//   columns:
//     time: time_s                          # needed when sample_rate_hz is absent
//     reference: excitation                 # the excitation (indirect; periodic bin detection)
//     input: command                        # plant input u
//     output: motor_position_m              # plant output y
//   method: periodic | welch                # default welch
//   estimator: h1 | h2 | indirect           # welch only (default h1)
//   welch: {segment_samples: 4096, overlap_fraction: 0.5, window: hann, detrend: constant}
//   periodic: {excitation_description: results/excite_axis/excitation.json,  # or period_samples
//              period_samples: 4096, transient_periods: 1}
//   band_hz: [0.5, 100]                     # optional: keep these frequencies
//   confidence_level: 0.95
//   hold_correction: none | zoh             # zoh: divide by the DAC's zero-order hold
//                                           # (estimate of the continuous plant; frf_estimate.h)
//
// Files written: frf.csv (frequency_hz, real, imag, weight, coherence_gamma2, sd_abs,
// ci_radius_abs and, periodic, noise_sd_abs, nonlinear_sd_abs; `weight` = 1/sd(ln|H|), which
// identify's default column detection reads), frf.json (frlq.frf_estimate v1), summary.txt,
// provenance.json, report.html (Bode plot with confidence band and coherence, frf_report.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "frf/frf_estimate.h"

namespace frlq::frf {

struct FrfConfig {
  std::string config_path;
  std::string config_text;
  std::string output_directory;
  std::vector<std::string> logs;
  std::optional<double> sample_rate_hz;
  std::string time_column, reference_column, input_column, output_column;
  bool periodic = false;
  FrfEstimator estimator = FrfEstimator::kH1;
  int segment_samples = 4096;
  double overlap_fraction = 0.5;
  WindowKind window = WindowKind::kHann;
  Detrend detrend = Detrend::kConstant;
  std::string excitation_description;  ///< periodic: excitation.json of frlq excite
  int period_samples = 0;              ///< periodic: when no description
  int transient_periods = 1;
  double band_min_hz = 0.0;
  double band_max_hz = std::numeric_limits<double>::infinity();
  double confidence_level = 0.95;
  bool zoh_correction = false;
};

FrfConfig LoadFrfConfig(const std::string& path);
FrfConfig ParseFrfConfig(const std::string& text, const std::string& label);

struct FrfOutcome {
  FrfEstimate estimate;
  std::string result_directory;
  std::string summary_text;
};

/// Reads the logs, estimates and writes the result folder atomically. InputError for bad
/// inputs (a missing column, logs of different rates, too short a log for one segment or two
/// periods, a description that does not match the sample rate).
FrfOutcome RunFrf(const FrfConfig& config, const std::string& command_line);

/// The frf.csv text of an estimate (header comment lines start with '#').
std::string FormatFrfCsv(const FrfEstimate& estimate, const std::string& comment);

}  // namespace frlq::frf
