// The configuration of a tuning run (configs/tune_*.yaml): which problem, which truth models,
// which design space, which objective and constraints, which optimizer, where the results go.
//
//   output_directory: results/tune_axis
//   problem: problems/<name>
//   parameters_file: results/identify_axis/calibrated_parameters.yaml  # optional override file
//   parameter_values: {m_carriage: 19.97}                             # optional, applied after it
//   design_model: rounded                                             # a key of design_model.yaml
//   design: {controller: frlq, variables: {...}, sections: [...]}     # see design_space.h
//   models:                       # the truth models; the run is judged on the worst of them
//     sweep: {stroke_offset_m: [-0.25, 0.0, 0.25]}   # any named parameters; cartesian product,
//                                                    # last parameter varies fastest
//     samples: {count: 4, seed: 7, relative_sd: {b_f: 0.2}}   # seeded log-normal draws
//   evaluation: {horizon_s: 1.5, sample_time_s: 0.001, servo_rate_hz: 2000,
//                discretization: zoh, position_output: ..., velocity_output: ...,
//                performance_output: ...}   # signal names default to the spec's `signals`
//   objective: feedback_disturbance  # settling_time | feedback_disturbance |
//                                    # forward_disturbance | peak_command | tracking_error
//   constraints: {settling_time_s: 0.45, command_limit_v: spec}
//                 # every limit is the spec's (problems/<name>/spec.yaml) unless given here;
//                 # a number here may only tighten it (stricter), and the result lists it
//   formulation: metrics             # metrics (NLopt default) | sampled (Ipopt default)
//   optimizer: {backend: nlopt, seed: 1, num_starts: 4, max_evaluations: 20000,
//               nlopt: {...}, ipopt: {...}}
//   verification: {samples: 256, seed: 1, objective_tolerance: 1.0e-3,
//                  landscape: [alpha_s, q], landscape_points: 31}   # optional; --verify N
//
// Deprecated names, accepted for one release with a warning: parameters (parameters_file),
// parameter_overrides (parameter_values), the one-parameter sweep models.<name>s_m (models.sweep.
// <name>_m; docs/config_reference.md lists it), models.parameter_samples (models.samples).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/yaml_view.h"
#include "tune/design_space.h"
#include "tune/nonlinear_verification.h"
#include "tune/optimizer_options.h"

namespace frlq {

enum class TuningObjective {
  kSettlingTime,         ///< worst-case settling time into the spec band, s (non-smooth:
                         ///< kinks, jumps where a lobe touches the band; Ipopt admits it)
  kFeedbackDisturbance,  ///< steady-state amplitude of the response to the problem's
                         ///< position_measurement disturbance test (spec.yaml), m
  kForwardDisturbance,   ///< same for the problem's command disturbance test, m
  kPeakCommand,          ///< max |u| during the step
  kTrackingError,        ///< integral of squared tracking error over the horizon, m² s (smooth)
};
const char* ToString(TuningObjective objective);
bool IsSmooth(TuningObjective objective);

/// How the spec enters the optimizer as constraints g(x) <= 0. The default for every backend is
/// kSampled (issue 10 item 4): with the metric constraints NLopt's COBYLA stalls at the kinks
/// of the settling time (on the canonical first-order problem at 585 counts, 28 % above the
/// optimum; with the sampled constraints it reaches Ipopt's optimum, 454.6 counts, to 3e-7).
/// The verdict is always the metrics' (spec_check), whichever formulation the optimizer saw.
enum class ConstraintFormulation {
  /// One constraint per spec item from the step metrics (settling time / limit - 1, ...):
  /// few constraints, non-smooth (the settling time jumps when the error's last band crossing
  /// moves to another oscillation); derivative-free backends only.
  kMetrics,
  /// The step response at every constraint sample t_k: y(t_k) <= (1 + overshoot) x_ref for all
  /// k, |y(t_k) - x_ref| <= band for every t_k >= settling time (as two one-sided constraints),
  /// |u(t_k)| <= command limit: many constraints, each smooth in the weights. Default.
  kSampled,
};
const char* ToString(ConstraintFormulation formulation);

/// A limit a config made stricter than the problem's spec (recorded in the result).
struct TightenedLimit {
  std::string key;           ///< "settling_time_s", "command_limit_v", ...
  std::optional<double> spec_value;  ///< the spec's value (unset: the spec has no such limit)
  double config_value = 0.0;
};

/// Default constraint window of the sampled formulation with the Ipopt backend, s
/// (TuningConstraints::constraint_window_s). 0.1 s: about half a period of the slowest
/// lightly damped closed-loop oscillation expected at these bandwidths, so that a window
/// rarely holds two separate peaks of one sign (where its maximum would switch between them
/// with a jump of the gradient); the canonical three-model problem then gives Ipopt about 200
/// rows instead of about 19,500 (measured: see tuning_problem.cc).
inline constexpr double kDefaultIpoptConstraintWindowS = 0.1;

/// The limits the optimizer enforces: the spec's, each possibly tightened by the config. No
/// defaults of their own: LoadTuningConfig fills every field from the problem's spec.
struct TuningConstraints {
  double settling_time_s = 0.0;
  double settling_band_m = 0.0;
  double overshoot_fraction_max = 0.0;
  double steady_state_error_max_m = 0.0;
  std::optional<double> command_limit;  ///< |u| limit, command units
  std::optional<double> phase_margin_deg_min;
  std::optional<double> gain_margin_db_min;
  /// The limits that differ from the spec (stricter), in key order.
  std::vector<TightenedLimit> tightened;
  /// Sample spacing of the sampled formulation's constraints, s (rounded to a whole number of
  /// simulation samples, at least one). Default 1 ms = every sample at the 1 kHz servo rate: with
  /// every sample constrained, the linearly interpolated response between samples stays inside
  /// the band too, so Ipopt's constraints and the metric (interpolated settling time) agree; a
  /// coarser grid lets the optimum leave the band between constraint samples.
  double constraint_sample_time_s = 0.001;
  /// Length of the windows over which the sampled formulation aggregates its constraint samples,
  /// s: each signal's rows (overshoot, band upper and lower from the settling time on, command
  /// upper and lower) are cut into consecutive windows of this length (rounded to a whole number
  /// of constraint samples, at least one; the last window of a signal may be shorter), and each
  /// window is one row, the maximum of its samples' rows. The feasible set is exactly the
  /// per-sample one (max_k g_k <= 0 iff every g_k <= 0); the row is continuous and piecewise
  /// smooth in the weights (its gradient is the active sample's, a generalized gradient where
  /// two samples tie). Range [0, horizon]; 0 = every sample its own row. Unset = the backend's
  /// default, kDefaultIpoptConstraintWindowS for Ipopt and 0 for NLopt (see tuning_problem.cc).
  std::optional<double> constraint_window_s;
  /// Relative safety margin on every limit (g = value/limit - (1 - margin)). Range [0, 0.1).
  /// Default 1e-4: 100 times the optimizer's default constraint tolerance (1e-6), so that a design
  /// the optimizer accepts as feasible meets the spec strictly, not only to within the tolerance.
  double constraint_margin = 1e-4;
};

/// One swept parameter of the truth-model set.
struct ParameterSweep {
  std::string name;            ///< a parameter of the problem's model.yaml
  std::vector<double> values;  ///< in the parameter's unit; at least one
};

/// The truth models a design is judged on (worst case): the cartesian product of the sweeps
/// (none: the nominal parameters), each with the nominal parameters and `parameter_sample_count`
/// seeded log-normal draws p = p0 * exp(sd * N(0, 1)).
struct TruthModelSet {
  std::vector<ParameterSweep> sweep;  ///< file order; the last varies fastest
  int parameter_sample_count = 0;
  std::uint64_t parameter_sample_seed = 1;
  /// name -> relative standard deviation of a log-normal perturbation.
  std::map<std::string, double> parameter_relative_sd;
  /// models.from_identification: truth models drawn from an identification result's
  /// covariance (fit.json; tune/identified_uncertainty.h), each draw combined with every sweep
  /// value. Empty = none.
  std::string identification_file;
  /// Draws that enter the worst case (models.from_identification.samples). Range [0, 1000].
  int identification_sample_count = 0;
  /// Seed of those draws (models.from_identification.seed). Default 1.
  std::uint64_t identification_seed = 1;
  /// Independent draws (another stream of the same seed) on which the tuned design is judged
  /// afterwards: the spec yield of the result (models.from_identification.validation_samples).
  /// Range [0, 10000]. Default 200.
  int validation_sample_count = 200;
};

/// `verification` section (or `frlq tune --verify N`): evidence of global optimality for small
/// design spaces (tune/tuning_verification.h). A Latin-hypercube sample of the free design
/// variables in the optimizer's [0, 1] coordinates (a log-scaled variable uniformly in its
/// logarithm), judged with the optimizer's objective, constraints and constraint tolerance
/// against the optimizer's best point; and the landscape over two free variables, the others at
/// the optimum (landscape.csv, drawn by `frlq report`).
struct VerificationSettings {
  /// Set by the section's presence or by --verify.
  bool enabled = false;
  /// Sample points. Range [1, 100000]. Default 256 (about 0.2 s on the canonical 3-model run).
  int samples = 256;
  /// Seed of the sample (recorded in the result). Range [0, 2^53]. Default 1.
  std::uint64_t seed = 1;
  /// Relative objective tolerance of the verdict (GlobalVerificationOptions). Range [0, 1).
  /// Default 1e-3.
  double objective_tolerance = 1e-3;
  /// Names of the two free design variables of the landscape; empty = the first two free
  /// variables (no landscape with fewer than two free variables).
  std::vector<std::string> landscape;
  /// Grid points per landscape axis: 0 = no landscape, else [3, 201]. Default 31 (961
  /// evaluations, about 0.6 s on the canonical 3-model run).
  int landscape_points = 31;
};

/// Largest verification.samples (and --verify N).
inline constexpr int kMaxVerificationSamples = 100000;

/// How each design is simulated. The loop signals and the disturbance tests are the problem's
/// (spec.yaml `signals`, `disturbances`); a signal name given here replaces the spec's.
struct EvaluationSettings {
  /// Step horizon, s. >= 10 samples. Default 1.5 s.
  double horizon_s = 1.5;
  /// Simulation sample time of a continuous controller, s. Default 1 ms.
  double sample_time_s = 1e-3;
  double servo_rate_hz = 0.0;  ///< 0 = continuous controller
  std::string discretization = "zoh";
  std::string position_output;     ///< empty = spec.signals.position_output
  std::string velocity_output;     ///< empty = spec.signals.velocity_output
  std::string performance_output;  ///< empty = spec.signals.performance_output
};

enum class GradientMethod { kExact, kFiniteDifference };
const char* ToString(GradientMethod method);  ///< "exact" / "finite_difference"

struct TuningConfig {
  std::string path;  ///< file the config came from
  std::string text;  ///< its full text (recorded in results)
  std::string output_directory;
  std::string problem_directory;
  std::string parameters_file;  ///< may be empty
  std::map<std::string, double> parameter_values;  ///< applied after parameters_file
  std::string design_model;  ///< empty = the problem's default
  DesignSpace design;
  TruthModelSet models;
  EvaluationSettings evaluation;
  TuningObjective objective = TuningObjective::kFeedbackDisturbance;
  TuningConstraints constraints;
  ConstraintFormulation formulation = ConstraintFormulation::kSampled;
  std::string backend = "nlopt";
  /// `optimizer.gradients`: how a gradient-based backend (Ipopt) gets the derivatives of the
  /// objective and constraints. kExact (the default): the exact sensitivities
  /// (control/design_sensitivity.h) whenever the design and objective have them
  /// (ExactGradientsUnsupported), else finite differences; kFiniteDifference: always finite
  /// differences (tune/finite_difference.h). Derivative-free backends (NLopt) ignore it.
  GradientMethod gradients = GradientMethod::kExact;
  /// True when the config wrote `gradients: exact` (then an unsupported design is an error
  /// rather than a fallback).
  bool gradients_explicit = false;
  OptimizerOptions optimizer;
  NLoptOptions nlopt;
  IpoptOptions ipopt;
  /// `nonlinear` section: verification of the best design (tune/nonlinear_verification.h).
  NonlinearVerificationSettings nonlinear;
  /// `verification` section: the global-optimality evidence (off unless given or --verify).
  VerificationSettings verification;
};

/// The constraint window in effect (TuningConstraints::constraint_window_s, or the backend's
/// default when unset), s; 0 = one row per constraint sample.
double EffectiveConstraintWindowS(const TuningConfig& config);

/// Empty when the exact gradients cover the config's design and objective (every objective
/// has them); otherwise why not (a free integral_weight).
std::string ExactGradientsUnsupported(const TuningConfig& config);

/// `frlq tune --verify N`: enables the verification with N samples (the section's other keys,
/// or their defaults, stay). Throws InputError naming --verify and the value unless N is in
/// [1, kMaxVerificationSamples].
void EnableVerification(TuningConfig& config, long long samples);

/// Loads and validates; every constraint is resolved against the problem's spec.yaml (absent
/// or "spec": the spec's value; a number: must be at least as strict, InputError otherwise).
/// Relative paths are relative to the current directory (the repository root in the shipped
/// scripts). Throws InputError naming file, key and value.
TuningConfig LoadTuningConfig(const std::string& path);
TuningConfig LoadTuningConfigString(const std::string& text, const std::string& file_label);

}  // namespace frlq
