// The configuration of an evaluation run (`frlq evaluate CONFIG`): which problem and models,
// which designs, how they are simulated, where the results go. The loop signals, the
// disturbance tests and every limit of "meets the spec" come from the problem
// (problems/<name>/spec.yaml), exactly as for `frlq tune` and `frlq run`.
//
//   output_directory: results/axis_evaluation
//   problem: problems/<name>
//   parameters_file: results/identify_axis/calibrated_parameters.yaml  # optional: adds the
//                                   # calibrated truth model ("truth_calibrated") to the models
//   design_model: rounded           # a key of design_model.yaml (default: its default)
//   evaluation: {horizon_s: 1.5, servo_rate_hz: 1000, discretization: zoh}  # as in tune configs
//   pd:                             # the PD baseline evaluated on every model, either
//     gains: {kp_per_m: 30, kd_per_m_s: 1}
//   # or a search per model: the gains with overshoot <= max_overshoot_fraction whose settling
//   # time is closest to target_settling_s (tune/pd_search.h), by the optimizer within the
//   # bounds min..max (method: optimizer) or over log-spaced grids (method: grid, the default,
//   # with count points per gain)
//   #   search: {method: optimizer, kp_per_m: {min: 5, max: 2000}, kd_per_m_s: {min: 0.05,
//   #            max: 100}, target_settling_s: 0.4, max_overshoot_fraction: 0.001}
//   designs:                        # FRLQ designs (first-order weight r (beta s+1)/(alpha s+1))
//     - {name: reference, alpha_s: 0.02, beta_s: 0.2, r: 1, q: 1000}
//   designs_file: designs.csv       # optional CSV (name,alpha_s,beta_s,r,q), fast metrics only
//   note_template: problems/<name>/note.md   # optional: NOTE.md filled from result.json
//   disturbance_simulation_s: 3.0   # length of the simulated step + feedback disturbance, s
//
// Deprecated names, accepted for one release with a warning: output (output_directory),
// parameter_overrides (parameters_file), designs[].alpha / .beta (alpha_s / beta_s),
// controller {implementation, servo_rate_hz, discretization} and simulation {horizon_s}
// (evaluation), pd.kp / pd.kd / pd.target_settling_s / pd.max_overshoot (pd.search ...),
// pd.gains.kp / .kd (kp_per_m / kd_per_m_s).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tune/pd_search.h"
#include "tune/tuning_config.h"

namespace frlq {

/// One FRLQ design of the evaluation (the first-order weight of frequency_weight.h).
struct EvaluationDesign {
  std::string name;
  double alpha_s = 0.0;  ///< weight pole time constant, s (> 0)
  double beta_s = 0.0;   ///< weight zero time constant, s (> 0)
  double r = 0.0;        ///< weight gain (> 0)
  double q = 0.0;        ///< output weight, 1/m² (> 0)
};

/// A log-spaced grid [min, max] with count points (count >= 2, 0 < min < max).
struct LogGrid {
  double min = 0.0;
  double max = 0.0;
  int count = 0;
  std::vector<double> Values() const;
};

/// The PD baseline: fixed gains, or a search per model.
struct PdBaseline {
  std::optional<double> kp_per_m;    ///< fixed gains (both set) ...
  std::optional<double> kd_per_m_s;
  /// ... or a search: by the optimizer or on the grids (tune/pd_search.h).
  PdSearchMethod method = PdSearchMethod::kGrid;
  LogGrid kp_grid, kd_grid;          ///< search bounds (min, max); count: the grid's only
  double target_settling_s = 0.0;    ///< search: settling time aimed at, s
  double max_overshoot_fraction = 0.0;  ///< search: overshoot allowed (fraction)
  bool fixed() const { return kp_per_m.has_value(); }
};

struct EvaluationConfig {
  std::string path;  ///< file the config came from
  std::string text;  ///< its full text (recorded in results)
  std::string output_directory;
  std::string problem_directory;
  std::string parameters_file;  ///< may be empty
  std::string design_model;     ///< empty = the problem's default
  EvaluationSettings evaluation;
  PdBaseline pd;
  std::vector<EvaluationDesign> designs;
  std::string designs_file;   ///< may be empty
  std::string note_template;  ///< may be empty
  /// Length of the simulated step with the feedback disturbance, s. > 0. Default 3 s.
  double disturbance_simulation_s = 3.0;
  /// `nonlinear` section: nonlinear verification of every design (tune/nonlinear_verification.h).
  NonlinearVerificationSettings nonlinear;
};

/// Loads and validates. Throws InputError naming file, key and value.
EvaluationConfig LoadEvaluationConfig(const std::string& path);
EvaluationConfig LoadEvaluationConfigString(const std::string& text,
                                            const std::string& file_label);

/// Reads a designs CSV: a header naming the columns alpha_s, beta_s, r, q and optionally name
/// (old headers alpha, beta accepted with a warning), one design per row; blank lines and lines
/// starting with '#' are skipped. Throws InputError naming file, line, column and value.
std::vector<EvaluationDesign> LoadDesignsCsv(const std::string& path);

}  // namespace frlq
