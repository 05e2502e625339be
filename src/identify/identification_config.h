// `frlq identify` configuration and run: fit named parameters of a problem's model to measured
// frequency-response data and write a result directory.
//
// Config (YAML; every key checked, unknown keys are errors; the key names of
// docs/identification.md):
//
//   output_directory: results/identify_axis  # the result folder (written atomically)
//   problem: problems/<name>                # directory holding model.yaml
//   model_file: model.yaml                      # optional, relative to problem
//   base_parameters: path/overrides.yaml        # optional override file applied first
//   measured_output: motor_position_m           # the model output the data measured
//   data:
//     file: problems/<name>/data/response.csv
//     band_hz: [0.1, 6]                         # optional: fit only these points
//     # optional column conventions (defaults: detect standard names, see frequency_data.h)
//     frequency_column, frequency_unit (hz | rad_s), response_form (auto | complex |
//     magnitude_phase), magnitude_column, magnitude_unit (db | absolute), phase_column,
//     phase_unit (deg | rad), real_column, imag_column, weight_column, coherence_column
//   free_parameters:                            # the fitted parameters (model names)
//     amplifier_gain: {initial: 10, lower: 1, upper: 1000, scale: log}
//     b_m: {lower: 1e-3, upper: 0.3}            # initial defaults to the model value,
//                                               # scale to log; lower/upper required
//   fit:                                        # all optional (FrequencyFitOptions defaults)
//     residual: log_magnitude_phase | relative_complex
//     phase_weight, loss (none | huber | cauchy), loss_scale, starts, start_spread, seed,
//     max_iterations, prior_weight, relative_singular_value_threshold, maximum_determined_sd,
//     minimum_rms_sensitivity, global_search (coordinate_scan | none), global_scan_factor,
//     global_scan_step, global_scan_rounds, noise_level, residual_floor, adequacy_threshold,
//     local_adequacy_threshold, adequacy_window, confirmation_step, outlier_threshold
//   calibration:
//     unidentifiable: initial | fitted          # initial (default): undetermined directions
//                                               # moved back to the initial values, keeping
//                                               # every determined combination; fitted: as fitted
//
// Deprecated (accepted with a warning on stderr for one release): run_name (the folder was
// <output_directory or results>/<run_name>), output (measured_output), parameters
// (free_parameters).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "identify/frequency_data.h"
#include "identify/frequency_fit.h"

namespace frlq {

/// Version of fit.json's layout ("schema": "frlq.identification_result"); raised on any change
/// that a reader could notice (docs/results.md).
inline constexpr int kIdentificationResultSchemaVersion = 1;

enum class UnidentifiablePolicy { kInitial, kFitted };

struct IdentificationConfig {
  std::string config_path;
  std::string config_text;
  std::string output_directory;  ///< the result folder
  std::string problem_directory;
  std::string model_file = "model.yaml";
  std::string base_parameters_file;  ///< "" for none
  std::string output_name;
  std::string data_file;
  FrequencyDataFormat data_format;
  double band_min_hz = 0.0;
  double band_max_hz = std::numeric_limits<double>::infinity();
  std::vector<FitParameter> parameters;  ///< initial = NaN means "the model's value"
  FrequencyFitOptions fit;
  UnidentifiablePolicy unidentifiable = UnidentifiablePolicy::kInitial;

  /// Path of the model file (problem_directory / model_file).
  std::string ModelPath() const;
};

/// Parses and validates a config file; InputError (file, line, key, value, expectation) on any
/// problem: unknown or missing keys, bad choices, bounds not ordered, an empty output_directory.
/// Deprecated keys print "warning: FILE: key 'OLD' is deprecated; use 'NEW'" on stderr.
IdentificationConfig LoadIdentificationConfig(const std::string& path);
IdentificationConfig ParseIdentificationConfig(const std::string& text, const std::string& label);

/// What a run produced (also written to the result directory).
struct IdentificationOutcome {
  FrequencyFitResult fit;
  std::vector<std::pair<std::string, double>> calibrated;  ///< values written to the overrides
  std::vector<PointResidual> calibrated_points;  ///< the written calibration against the data
  double calibrated_max_abs_magnitude_error_db = 0.0;
  double calibrated_max_abs_phase_error_deg = 0.0;
  double calibrated_rms_magnitude_error_db = 0.0;
  double calibrated_rms_phase_error_deg = 0.0;
  /// Sentences for the summary: fitted parameters that moved by a factor near 2 pi or (2 pi)^2
  /// from their starts (a Hz / rad/s confusion), the calibration fallback, ...
  std::vector<std::string> warnings;
  std::string result_directory;
  std::string summary_text;
};

/// Loads the model and data, fits, and writes <output_directory>/ atomically:
///   fit.json                     parameters with uncertainty, correlations, identifiability,
///                                quality, Ceres summary, provenance
///   summary.txt                  the same, readable
///   calibrated_parameters.yaml   `parameters: {name: value}` for --parameters of frlq tune /
///                                evaluate / model
///   residuals.csv                per-point data, model and errors
///   provenance.json              config text, git commit, seeds
/// Throws InputError for bad inputs; a fit that does not converge, does not explain the data or
/// sits at a bound is reported in the outcome (fit.status) and still written.
IdentificationOutcome RunIdentification(const IdentificationConfig& config,
                                        const std::string& command_line);

}  // namespace frlq
