// The configuration of a tuning run (configs/tune_*.yaml): which problem, which truth models,
// which design space, which objective and constraints, which optimizer, where the results go.
//
//   output_directory: results/tune_iibm_frlq
//   problem: problems/iibm_axis1
//   parameters: results/identify_iibm/calibrated_parameters.yaml   # optional override file
//   parameter_overrides: {m_carriage: 19.97}                       # optional, applied after it
//   design_model: rounded                                           # a key of design_model.yaml
//   design: {controller: frlq, variables: {...}, sections: [...]}   # see design_space.h
//   models:                       # the truth models; the run is judged on the worst of them
//     carriage_offsets_m: [-0.2794, 0.0, 0.2794]
//     parameter_samples: {count: 4, seed: 7, relative_sd: {b_f: 0.2}}
//   evaluation: {horizon_s: 1.5, sample_time_s: 0.001, servo_rate_hz: 2000,
//                discretization: zoh, feedback: {...}}
//   objective: feedback_disturbance  # settling_time | feedback_disturbance |
//                                    # forward_disturbance | peak_command | tracking_error
//   constraints: {settling_time_s: spec, overshoot_fraction_max: spec,
//                 steady_state_error_max_m: spec, command_limit_v: 12,
//                 phase_margin_deg_min: 30, gain_margin_db_min: 6}
//   formulation: metrics             # metrics (NLopt default) | sampled (Ipopt default)
//   optimizer: {backend: nlopt, seed: 1, num_starts: 4, max_evaluations: 20000,
//               nlopt: {...}, ipopt: {...}}
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/yaml_view.h"
#include "tune/design_space.h"
#include "tune/optimizer_options.h"

namespace frlq {

enum class TuningObjective {
  kSettlingTime,         ///< worst-case settling time into the spec band, s (non-smooth)
  kFeedbackDisturbance,  ///< steady-state amplitude of the response to the 36 rad/s sinusoid
                         ///< added to the position feedback (paper Fig. 10), m
  kForwardDisturbance,   ///< same for the sinusoid added to the command (paper Fig. 11), m
  kPeakCommand,          ///< max |u| during the step
  kTrackingError,        ///< integral of squared tracking error over the horizon, m² s (smooth)
};
const char* ToString(TuningObjective objective);
bool IsSmooth(TuningObjective objective);

/// How the spec enters the optimizer as constraints g(x) <= 0.
enum class ConstraintFormulation {
  /// One constraint per spec item from the step metrics (settling time / limit - 1, ...):
  /// few constraints, non-smooth (settling time jumps between samples); for NLopt.
  kMetrics,
  /// The step response at every constraint sample t_k: y(t_k) <= (1 + overshoot) x_ref for all
  /// k, |y(t_k) - x_ref| <= band for every t_k >= settling time (as two one-sided constraints),
  /// |u(t_k)| <= command limit: many smooth constraints; for Ipopt.
  kSampled,
};
const char* ToString(ConstraintFormulation formulation);

struct TuningConstraints {
  double settling_time_s = 0.5;
  double settling_band_m = 3.175e-3;
  double overshoot_fraction_max = 0.05;
  double steady_state_error_max_m = 3.175e-3;
  std::optional<double> command_limit;  ///< |u| limit, command units
  std::optional<double> phase_margin_deg_min;
  std::optional<double> gain_margin_db_min;
  /// Sample spacing of the sampled formulation's constraints, s (rounded to a whole number of
  /// simulation samples, at least one). Default 1 ms = every sample at the 1 kHz servo rate: with
  /// every sample constrained, the linearly interpolated response between samples stays inside
  /// the band too, so Ipopt's constraints and the metric (interpolated settling time) agree; a
  /// coarser grid lets the optimum leave the band between constraint samples.
  double constraint_sample_time_s = 0.001;
  /// Relative safety margin on every limit (g = value/limit - (1 - margin)). Range [0, 0.1).
  /// Default 1e-4: 100 times the optimizer's default constraint tolerance (1e-6), so that a design
  /// the optimizer accepts as feasible meets the spec strictly, not only to within the tolerance.
  double constraint_margin = 1e-4;
};

struct TruthModelSet {
  std::vector<double> carriage_offsets_m = {0.0};
  int parameter_sample_count = 0;
  std::uint64_t parameter_sample_seed = 1;
  /// name -> relative standard deviation of a log-normal perturbation.
  std::map<std::string, double> parameter_relative_sd;
};

struct EvaluationSettings {
  double horizon_s = 1.5;
  double sample_time_s = 1e-3;
  double servo_rate_hz = 0.0;  ///< 0 = continuous controller
  std::string discretization = "zoh";
  std::string position_output = "carriage_position_m";
  std::string velocity_output = "carriage_velocity_m_s";
  std::string performance_output = "carriage_position_m";
  double disturbance_frequency_rad_s = 36.0;
  double disturbance_amplitude_counts = 10000.0;
};

struct TuningConfig {
  std::string path;  ///< file the config came from
  std::string text;  ///< its full text (recorded in results)
  std::string output_directory;
  std::string problem_directory;
  std::string parameters_file;  ///< may be empty
  std::map<std::string, double> parameter_overrides;
  std::string design_model;  ///< empty = the problem's default
  DesignSpace design;
  TruthModelSet models;
  EvaluationSettings evaluation;
  TuningObjective objective = TuningObjective::kFeedbackDisturbance;
  TuningConstraints constraints;
  ConstraintFormulation formulation = ConstraintFormulation::kMetrics;
  std::string backend = "nlopt";
  OptimizerOptions optimizer;
  NLoptOptions nlopt;
  IpoptOptions ipopt;
};

/// Loads and validates; spec-valued constraints ("spec") are resolved from the problem's
/// spec.yaml. Relative paths are relative to the current directory (the repository root in the
/// shipped scripts). Throws InputError naming file, key and value.
TuningConfig LoadTuningConfig(const std::string& path);
TuningConfig LoadTuningConfigString(const std::string& text, const std::string& file_label);

}  // namespace frlq
