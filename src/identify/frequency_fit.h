// Fitting named model parameters to frequency-response data, with uncertainty and
// identifiability analysis.
//
// Given data H_k at omega_k (FrequencyData) and a model H(j omega; p) (FrequencyResponseModel),
// FitFrequencyResponse minimises
//     sum_k rho( w_k^2 ( r_mag,k^2 + (phase_weight r_phase,k)^2 ) )
// over the free parameters p within bounds, with Ceres (Levenberg-Marquardt, automatic
// derivatives, one residual block of two residuals per frequency point) and rho an optional
// robust loss. Residuals (ResidualType):
//   kLogMagnitudePhase: r_mag = ln|H(p)/H_k| (nepers; 1 Np = 8.686 dB),
//                       r_phase = atan2(Im, Re) of H(p)/H_k (rad, wrapped: no 2 pi jumps)
//   kRelativeComplex:   r = (H(p) - H_k) / |H_k|, real and imaginary parts
// Positive parameters are searched in theta = ln p (ParameterScale::kLog): steps are relative,
// and identifiability directions read as products/ratios of powers of parameters.
//
// After the fit, the Jacobian J of the weighted residuals with respect to theta gives
//   - the covariance s^2 (J'J)^+ (ceres::Covariance, DENSE_SVD pseudo-inverse), with
//     s^2 = SSR / (N - p) the residual variance (N residuals, p free parameters);
//   - the identifiability directions: right singular vectors v_i of J with singular value
//     sigma_i; a direction with sigma_i / sigma_max below a threshold, whose combination
//     theta'v_i would have a standard deviation above a threshold, or whose RMS effect on the
//     response per e-fold change is below a threshold (needed for noise-free data, where
//     s^2 ~ 0 makes every sd look tight), is "not determined by the data". A parameter with a
//     significant component in such a direction is reported as not identifiable, with standard
//     deviation +infinity: the pseudo-inverse alone would give it a spuriously small one.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "identify/frequency_data.h"
#include "identify/frequency_model.h"

namespace frlq {

enum class ParameterScale {
  kLog,     ///< theta = ln p; p must stay positive (bounds > 0). For stiffness, friction, gain.
  kLinear,  ///< theta = p.
};

/// One free parameter of the fit: its name in the model, start value and bounds (model units).
struct FitParameter {
  std::string name;
  double initial = 1.0;
  double lower = 0.0;  ///< for kLog: > 0
  double upper = std::numeric_limits<double>::infinity();
  ParameterScale scale = ParameterScale::kLog;
};

enum class ResidualType { kLogMagnitudePhase, kRelativeComplex };
enum class RobustLoss { kNone, kHuber, kCauchy };

struct FrequencyFitOptions {
  ResidualType residual_type = ResidualType::kLogMagnitudePhase;
  /// Multiplies the phase residual (rad) relative to the log-magnitude residual (Np). 1 treats
  /// 1 rad of phase like a factor e in magnitude, which is what multiplicative complex noise
  /// gives (equal variance in ln|H| and arg H). Range > 0.
  double phase_weight = 1.0;
  RobustLoss loss = RobustLoss::kNone;
  /// Scale a of the robust loss, in units of the weighted residual: points whose residual norm
  /// exceeds ~a are down-weighted. For 2 % noise with unit weights, 0.05 (2.5 sigma). Range > 0.
  double loss_scale = 0.05;
  /// Number of Levenberg-Marquardt starts: the first from FitParameter::initial, the others
  /// drawn log-uniformly (kLog) within a factor `start_spread` of the initial value, or
  /// uniformly (kLinear) within +- start_spread of it, clipped to the bounds. Range >= 1.
  int num_starts = 1;
  std::uint64_t seed = 1;  ///< seed of the multi-start draws (std::mt19937_64)
  /// Spread of random starts about the initial value (factor for kLog, > 1; +- absolute for
  /// kLinear). 3 explores a decade around a prior value without wandering into regions where
  /// a lightly damped model's cost has spurious minima. Range > 0 (and > 1 for kLog).
  double start_spread = 3.0;
  int max_iterations = 200;            ///< per start; range >= 1
  double function_tolerance = 1e-12;   ///< Ceres relative cost decrease for convergence
  double parameter_tolerance = 1e-10;  ///< Ceres relative step size for convergence
  double gradient_tolerance = 1e-14;   ///< Ceres max-norm of the projected gradient
  /// A direction of theta-space is undetermined when sigma_i / sigma_max is below this. The
  /// covariance pseudo-inverse drops the same directions (min_reciprocal_condition_number is its
  /// square). 1e-6 is well above double rounding of J'J (1e-16 relative in sigma^2 terms)
  /// and below any physically meaningful sensitivity ratio. Range (0, 1).
  double relative_singular_value_threshold = 1e-6;
  /// A direction (and parameters along it) is also undetermined when the standard deviation of
  /// its combination in theta-space exceeds this: for kLog, 1.0 means the data cannot tell the
  /// value within a factor e ~ 2.7. Range > 0.
  double maximum_determined_sd = 1.0;
  /// A parameter with |v_i| above this in an undetermined unit direction v is not identifiable.
  /// 0.1 ignores the small leakage of well-determined parameters into a null direction.
  double identifiability_component_threshold = 0.1;
  /// A direction is also undetermined when an e-fold change of its combination moves the
  /// response by less than this RMS (weighted residual units per point; for unit weights a
  /// relative response change: 1e-3 = 0.0087 dB / 0.057 deg, below any analyzer's
  /// repeatability). This criterion does not depend on the residual level, so it also works
  /// for noise-free or model-mismatch data where s^2 ~ 0 makes every sd look tight. Range >= 0.
  double minimum_rms_sensitivity = 1e-3;
  /// Weight of a weak prior residual prior_weight * (theta_i - theta_i,initial) per parameter
  /// (0: none). It keeps directions the data do not determine at their initial (prior) values
  /// instead of letting them drift to arbitrary values or bounds; keep it small (1e-3) so that
  /// it does not bias determined parameters. The identifiability analysis and the covariance use
  /// the data residuals only. Range >= 0.
  double prior_weight = 0.0;

  bool IsValid(std::string* error) const;
};

/// Fitted value and uncertainty of one parameter.
struct FittedParameter {
  std::string name;
  ParameterScale scale = ParameterScale::kLog;
  double initial = 0.0;
  double lower = 0.0, upper = 0.0;
  double value = 0.0;
  /// Standard deviation of theta (ln p for kLog: a relative standard deviation; p for kLinear);
  /// +infinity when not identifiable.
  double theta_sd = std::numeric_limits<double>::infinity();
  /// Standard deviation of p (linearised: p * theta_sd for kLog); +infinity when not
  /// identifiable.
  double sd = std::numeric_limits<double>::infinity();
  bool identifiable = false;
  bool at_bound = false;  ///< within 1e-6 (relative in theta) of a bound: sd is not reliable
};

/// A right singular vector of the weighted Jacobian (in theta-space).
struct IdentifiabilityDirection {
  std::vector<double> direction;  ///< unit vector, one entry per parameter, largest entry > 0
  double singular_value = 0.0;
  double relative_singular_value = 0.0;  ///< singular_value / largest singular value
  /// Standard deviation of direction'theta, s / singular_value (+infinity if singular_value 0).
  double sd = 0.0;
  /// RMS change of the weighted residuals per point for a unit change of direction'theta.
  double rms_sensitivity = 0.0;
  bool determined = false;
  /// Readable combination, e.g. "k_a^1 * k_b^-1" (exponents of the parameters along the
  /// direction, normalised so the largest is 1, entries below 0.05 dropped).
  std::string combination;
  /// Sentence for reports: "k_a^1 * k_b^-1 determined (sd 0.3 %)" or
  /// "belt_EA not determined by the data (0.1-6 Hz)".
  std::string description;
};

/// Model and data at one frequency, and their differences.
struct PointResidual {
  double omega_rad_s = 0.0;
  Complex<double> data, model;
  double weight = 1.0;
  double magnitude_error_db = 0.0;  ///< 20 log10 |model / data|
  double phase_error_deg = 0.0;     ///< arg(model / data), wrapped to (-180, 180]
  double data_magnitude_db = 0.0, data_phase_deg = 0.0;    ///< data phase unwrapped
  double model_magnitude_db = 0.0, model_phase_deg = 0.0;  ///< data phase + error
};

enum class FitTermination {
  kConverged,      ///< Ceres converged (CONVERGENCE) from the best start
  kNoConvergence,  ///< iteration limit or no usable solution from any start
  kFailure,        ///< Ceres failed or the model returned non-finite values
};
std::string ToString(FitTermination termination);

struct FrequencyFitSummary {
  FitTermination termination = FitTermination::kFailure;
  std::string message;
  int num_starts = 0;
  int best_start = -1;
  int num_converged_starts = 0;
  int num_iterations = 0;     ///< of the best start
  double initial_cost = 0.0;  ///< of the best start (Ceres cost: half the sum of squares)
  double final_cost = 0.0;
  double total_time_s = 0.0;       ///< all starts plus covariance
  std::string ceres_brief_report;  ///< of the best start
  std::string ceres_full_report;
  bool covariance_computed = false;
  std::string covariance_message;

  std::string BriefReport() const;
  std::string FullReport() const;
};

struct FrequencyFitResult {
  FrequencyFitSummary summary;
  std::vector<FittedParameter> parameters;
  /// Correlation matrix of theta (row-major, p x p); NaN for non-identifiable parameters.
  std::vector<std::vector<double>> correlation;
  std::vector<IdentifiabilityDirection> directions;  ///< by decreasing singular value
  std::vector<PointResidual> points;
  int num_residuals = 0;
  double residual_variance = 0.0;  ///< s^2 = SSR / (N - p) of the weighted residuals
  double rms_magnitude_error_db = 0.0;
  double rms_phase_error_deg = 0.0;
  double max_abs_magnitude_error_db = 0.0;
  double max_abs_phase_error_deg = 0.0;
  std::string band_description;  ///< "0.1-6 Hz"

  bool converged() const { return summary.termination == FitTermination::kConverged; }
  /// Fitted values by name, in model order.
  std::vector<std::pair<std::string, double>> Values() const;
};

/// Fits `model` to `data`. `parameters` lists every model parameter (by name, any order; the
/// result is in model order). Throws InputError when options or parameter specs are invalid
/// (names, bounds, initial value outside bounds, non-positive bound for kLog) or when there are
/// fewer residuals than parameters. Numerical failure is reported in the result's summary.
FrequencyFitResult FitFrequencyResponse(const FrequencyResponseModel& model,
                                        const FrequencyData& data,
                                        const std::vector<FitParameter>& parameters,
                                        const FrequencyFitOptions& options = {});

/// Model/data comparison at fixed parameter values (no fit), e.g. for a nominal model.
/// RMS and largest absolute magnitude (dB) and phase (deg) errors of per-point residuals.
struct ResidualStatistics {
  double rms_magnitude_error_db = 0.0;
  double rms_phase_error_deg = 0.0;
  double max_abs_magnitude_error_db = 0.0;
  double max_abs_phase_error_deg = 0.0;
};
/// Statistics of `points` (all zero when empty).
ResidualStatistics SummarizeResiduals(const std::vector<PointResidual>& points);

std::vector<PointResidual> CompareFrequencyResponse(const FrequencyResponseModel& model,
                                                    const FrequencyData& data,
                                                    const std::vector<double>& parameters);

}  // namespace frlq
