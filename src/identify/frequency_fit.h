// Fitting named model parameters to frequency-response data, with uncertainty, identifiability
// analysis and a goodness-of-fit verdict.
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
// Global stage (GlobalSearch::kCoordinateScan, the default). Lightly damped mechanical modes
// (damping ratios ~1e-3 and below) are narrower than the spacing of the measured points, so the
// cost as a function of a stiffness or mass is a row of narrow valleys, one per position of each
// mode between two data points; Levenberg-Marquardt converges only from inside the right valley
// (a few percent). The fit therefore alternates
//   (1) a 1-D global scan of the SAME cost along each parameter in turn (Gauss-Seidel order),
//       over a factor `global_scan_factor` either side of the current value, with a grid step of
//       half the median log-spacing of the data frequencies (a mode's frequency moves by one
//       point spacing when a stiffness or mass moves by two: every valley gets >= 2 samples);
//   (2) a Levenberg-Marquardt polish from the scanned point,
// until a round no longer lowers the cost by a residual variance; then each parameter's profile
// is searched for other valleys within 3 sd, and the polish is tried from the two best. Why this and not NLopt's global algorithms or peak
// matching: the valleys are ~0.05 wide in ln p; DIRECT/CRS/MLSL would need thousands of
// evaluations per dimension to land in one in 6-D, whereas the cost is nearly separable across
// parameters that act on different modes (a gain shifts every point equally; each stiffness
// moves its own modes), so 1-D scans (~100 evaluations each, ~50 us per evaluation in doubles)
// find each valley directly, and the polish then fixes the couplings. Peak matching would need
// the modes visible as peaks, which a sparse sweep of modes narrower than its spacing does not
// show. Multi-start (num_starts > 1) is still available on top. A parameter the search leaves
// at a bound it did not start at is polished once more from its start value (the others now
// right); the interior minimum is kept unless the bound is better by a residual variance.
//
// The verdict on each valley is not local (profile check, after the fit): each parameter's 1-D
// profile (others at the fit) on a fine grid (profile_step, ~20 points per valley) gives the
// likelihood-ratio set {cost within profile_level^2 / 2 residual variances of the fit's}. Its
// half-width / profile_level bounds the sd from below: a lightly damped mode next to a measured
// point makes the curvature far sharper than the valley is wide. A point of that set in ANOTHER
// valley (past a cost barrier, the mode moved past another measured point) means the data
// cannot tell the two values apart: the parameter is reported not identifiable, with the other
// value (FittedParameter::alternative_value), however sharp its local curvature. A sparse sweep
// at 2 % noise shows a structure mode of damping ~1e-3 barely, and then this is the true
// verdict: the other valley fits the data as well as the truth does. The set is then widened by
// a profile likelihood proper, the others RE-FITTED with the parameter pinned (a few warm-started
// Levenberg-Marquardt re-fits, kProfileRefitIterations each, from the fit and, when that lands
// above the level, from the undetermined parameters' start values): just past the edge of the
// reported interval (1.25 times its half-width) and beyond (growing by 1.5), and at the lowest
// 1-D sub-valley within two point spacings (the mode on the other side of a measured point,
// which the adapting gain and stiffnesses can make as good as the fit). A parameter whose sd, local or from that profile,
// exceeds maximum_determined_sd is reported not identifiable (it is a unit direction, judged
// like the directions below).
//
// After the fit, the Jacobian J of the weighted residuals with respect to theta (parameters at a
// bound removed: they are reported `at_bound`, never "determined") gives
//   - the covariance sum_i sd_i^2 v_i v_i' over the singular directions (s^2 (J'J)^+ when all
//     are determined locally), with s^2 = max(SSR / (N - p), residual_floor^2) the residual
//     variance (N residuals, p free parameters), sd_i = s / sigma_i for a determined direction
//     (the finite step's sd when only that step determined it) and maximum_determined_sd for an
//     undetermined one (the least spread its verdict allows; its s / sigma_i would leak e^several
//     into the parameters that barely touch it);
//   - the identifiability directions: right singular vectors v_i of J with singular value
//     sigma_i; a direction with sigma_i / sigma_max below a threshold, whose combination
//     theta'v_i would have a standard deviation above a threshold, or whose RMS effect on the
//     response per e-fold change is below a threshold (needed for noise-free data, where
//     s^2 ~ 0 makes every sd look tight), is "not determined by the data". A parameter with a
//     significant component in such a direction is reported as not identifiable, with standard
//     deviation +infinity: the pseudo-inverse alone would give it a spuriously small one.
//     Each undetermined direction is confirmed by a finite (non-local) step along it: when a
//     step of `confirmation_step` in theta changes the response by more than the criteria allow
//     IN BOTH SENSES, also with the other directions re-fitted (a profile along the direction,
//     on the affine set u'theta = const), the direction is reported as determined after all
//     (the local analysis was misleading); a wall on one side only (a belt the band sees only as
//     "not softer than", flat towards rigid) is a bound, not a determination, and a rise that
//     the re-fit removes (the straight step left the curved null set of a determined sum) is
//     none. The covariance spans the directions, each with its sd (the finite step's for those
//     it determined, maximum_determined_sd for the undetermined ones).
//   - determined combinations (DeterminedCombination), formed inside the undetermined subspace
//     U: a parameter whose own axis lies within 30 degrees of U varies on its own (a belt
//     stiffness the band bounds from one side only) and joins no combination (its axis is
//     removed from U); a pair of log-scale parameters forms one when U holds a direction on that
//     pair alone. It is reported as a sum p_a + c p_b, c = -p_a v_a / (p_b v_b) from the local
//     sensitivities v (when the parameters trade in opposite senses, e.g. reflected inertias
//     J_m + r^2 M_L and frictions b_m + r^2 b_L), or as a product of powers (a genuine power
//     law), whichever null curve changes the cost less over a finite step; it must be constant
//     along all of U; value and sd (over the determined directions).
//
// Priors (prior_weight > 0) act ONLY along the undetermined directions: after the search, the
// fit is polished again with the residual prior_weight * U'(theta - theta_initial), U the
// undetermined directions, so undetermined parameters return to their initial values without
// moving any combination the data determine (a full-rank prior would bias them). The polish
// starts from the fit with the undetermined directions moved to the prior mean and each
// determined sum restored by scaling its members together (the null set of a sum is curved in
// theta; creeping along it from the fit took hundreds of iterations), and
// falls back to the fit when that ends higher; it has its own budget,
// final_polish_max_iterations.
//
// Two verdicts are kept apart (FitStatus): the optimizer converged (FitTermination), and the
// model explains the data (ModelAdequacy): the residuals are compared with the noise level,
// given (noise_level) or estimated robustly from successive differences of the residuals (white
// noise differs from point to point, a model error is smooth in frequency); a mean square of
// normalised residuals (each point clipped at 16 = a 4-sigma residual only when a robust loss
// declares gross errors possible; unclipped otherwise, so that a misfit confined to the one or
// two points next to a resonance narrower than the point spacing, e.g. a missing damper, counts
// in full) above `adequacy_threshold` (default 1 + 8/sqrt(N)), or above
// `local_adequacy_threshold` in any window of `adequacy_window` neighbouring points (structure
// near a resonance), or a damping score at a narrow feature of the fitted model above its
// Bonferroni limit (`resonance_test_level`: a pole or zero narrower than the point spacing whose
// damping the model gets wrong leaves a phase residual ~ zeta / d on the one or two points at
// relative distance d either side, odd about the feature, too small for a window mean but
// matched by the score against -j d ln H / d ln omega), makes the fit kFitInadequate, with the
// disagreeing bands listed. A parameter at a bound makes it kAtBound.
//
// Outliers (with a robust loss only, FrequencyFitOptions::outlier_threshold): after the robust
// fit, points whose residual exceeds the threshold in robust sd (MAD) are rejected and the whole
// fit is repeated without the loss on the others; that fit is reported (estimate, covariance,
// profiles and adequacy of clean points), with the rejected points in
// FrequencyFitResult::outliers.
#pragma once

#include <cstdint>
#include <functional>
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
/// Global stage before (and between) the Levenberg-Marquardt polishes (see the file comment).
enum class GlobalSearch {
  kNone,            ///< local fits from the starts only
  kCoordinateScan,  ///< alternating 1-D scans of the cost and polishes (default)
};

/// Where a running fit is, for a progress display (FrequencyFitOptions::progress).
struct FitProgress {
  enum class Stage {
    kSearch,          ///< a start's global scans and Levenberg-Marquardt polishes
    kPriorPolish,     ///< the final polish with the null-space prior
    kIdentifiability  ///< the identifiability analysis and covariance (no Ceres iterations)
  };
  Stage stage = Stage::kSearch;
  int start = 0;       ///< 0-based index of the current start (kSearch)
  int num_starts = 1;  ///< FrequencyFitOptions::num_starts
  int round = 0;       ///< 0-based global-scan round of the current start (kSearch)
  int iterations = 0;  ///< Ceres iterations so far, every solve of the fit
  double cost = std::numeric_limits<double>::quiet_NaN();  ///< Ceres cost now (1/2 SSR)
  /// Lowest final cost of a finished start; +infinity before the first.
  double best_cost = std::numeric_limits<double>::infinity();
  double elapsed_s = 0.0;  ///< wall time since FitFrequencyResponse began, seconds
};
const char* ToString(FitProgress::Stage stage);
/// One line such as "start 2/4 round 3  iter 57  cost 1.234e-03  best 1.1e-03  2.1 s".
std::string FormatFitProgress(const FitProgress& progress);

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
  /// Iterations of the final polish with the null-space prior (prior_weight > 0). On
  /// band-limited data several directions are nearly flat and the null sets of determined sums
  /// are curved in theta, so Levenberg-Marquardt creeps: up to 573 iterations were measured on
  /// the two-mass drive's 0.1-6 Hz property draws (a trust-region dogleg and non-monotonic
  /// steps did not converge faster), each ~0.3 ms there. A stop on this budget is reported as
  /// no_convergence. Range >= 1.
  int final_polish_max_iterations = 1000;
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
  /// Weight of the prior residual prior_weight * U'(theta - theta_initial), U the directions the
  /// data leave undetermined (only those: it cannot bias a determined combination). It keeps such
  /// directions at their initial (prior) values instead of letting them drift to arbitrary values
  /// or bounds. During the search a full-rank prior of the same weight regularises the flat
  /// directions; it is replaced by the null-space prior for the final polish, from which the
  /// determined directions return to where the data alone put them. The
  /// identifiability analysis and the covariance use the data residuals only. Range >= 0.
  double prior_weight = 1e-2;

  GlobalSearch global_search = GlobalSearch::kCoordinateScan;
  /// Range of each 1-D scan: a factor either side of the current value (kLog), or
  /// +-(factor - 1)|value| (kLinear), clipped to the bounds. 2 covers +-40 % errors of the start
  /// with margin; the polish and the next round reach further. Range > 1.
  double global_scan_factor = 2.0;
  /// Grid step of the scans in theta; 0: half the median ln(omega_{k+1}/omega_k) of the data
  /// (resolves the valley of a mode whose frequency goes as p^(+-1/2)). Range >= 0.
  double global_scan_step = 0.0;
  int global_scan_max_points = 400;  ///< per scan (caps the step for dense data); range >= 3
  int global_scan_rounds = 6;        ///< scan + polish rounds at most; range >= 1

  /// Standard deviation of the weighted residuals expected from measurement noise (for unit
  /// weights: relative, 0.01 = 0.087 dB / 0.57 deg). 0: estimate it from the residuals
  /// (successive differences, see ModelAdequacy). Give it for data whose noise is not white
  /// (smoothed or averaged analyzer data) or for noise-free derived data. Range >= 0.
  double noise_level = 0.0;
  /// Floor of the residual standard deviation used for the covariance and the adequacy test
  /// (weighted units; for unit weights 1e-5 = 8.7e-5 dB / 5.7e-4 deg): below any analyzer's
  /// resolution, above the rounding of data files written with >= 7 significant digits. On
  /// noise-free data it keeps the reported sd from collapsing to rounding noise. Range > 0.
  double residual_floor = 1e-5;
  /// The fit is inadequate when the mean of min(z^2, 16) (no clip with RobustLoss::kNone; see
  /// the file comment) over the N points (z^2 averaged over
  /// magnitude and phase) exceeds this, z the residual over the noise level. White noise gives
  /// 1 with a standard error of ~1.6/sqrt(N) (including the noise estimate's own scatter);
  /// 0 means 1 + 8/sqrt(N), about 5 standard errors (1.46 for 300 points, 1.89 for 80).
  /// Range 0 or > 1.
  double adequacy_threshold = 0.0;
  /// ... or when that mean over any window of `adequacy_window` neighbouring points exceeds
  /// this (a structured misfit near a resonance; one clipped outlier adds at most 16/window).
  /// Range > adequacy_threshold.
  double local_adequacy_threshold = 6.0;
  int adequacy_window = 9;  ///< points per window; range >= 3
  /// Family-wise false-alarm probability of the per-feature damping test (see the file
  /// comment): at each narrow feature of the fitted model (a local maximum of
  /// |d ln H / d ln omega| >= 10 at a data point: a lightly damped pole or zero), the score
  /// statistic T = (g'z)^2 / g'g of the normalised residuals z in the window of adequacy_window
  /// points around it against g = -j d ln H / d ln omega (the signature of more, or less,
  /// damping of that feature: a phase residual ~ zeta / d at relative distance d, odd about the
  /// feature, which a window mean cannot see when the feature is narrower than the point
  /// spacing). T is chi-square(1) on white noise, less after the fit (the fit's own directions
  /// are projected out); the fit is inadequate when T exceeds the two-sided normal quantile
  /// squared at this level divided by the number of features (Bonferroni; 16.4 for 2 features
  /// at 1e-4). 1e-4: over 260 fits of correct models (the 240 identification property fits:
  /// three model families, clean / 2 % / outliers / 0.1-6 Hz; and 20 two-mass fits at 0.5 %
  /// noise) the largest T was 0.25 x its limit (3.7 against 15.1), while the two-mass drive
  /// fitted without its belt damper (damping ratio 3.5e-4) is caught on 18 / 20 draws (the
  /// other two: T 10.9 and 6.5; on the second the full model's likelihood ratio cannot exclude
  /// the undamped one either). 0 disables the test. Range [0, 1).
  double resonance_test_level = 1e-4;
  /// Finite step (in theta) along each undetermined direction for the non-local confirmation,
  /// and along the null curves of the sum / product forms of combinations. 0.5 is a factor 1.65.
  /// Range > 0.
  double confirmation_step = 0.5;
  /// Grid step (in theta) of the profile check after the fit; 0: a tenth of the median
  /// ln(omega_{k+1}/omega_k) of the data, so that a lightly damped mode (frequency ~ p^(+-1/2))
  /// moves by 1/20 of a point spacing per step and every valley between two measured points
  /// gets ~20 samples. The check scans each parameter over the global_scan_factor range (others
  /// at the fit), at most 2 * global_scan_max_points points. Range >= 0.
  double profile_step = 0.0;
  /// Likelihood-ratio level of the profile check, in standard deviations: the profile set is
  /// the grid points whose cost is within profile_level^2 / 2 residual variances of the fit's
  /// (3: a 99.7 % interval for one parameter). Its half-width / profile_level is the profile
  /// sd; a point of the set in ANOTHER valley (beyond a cost barrier and more than two point
  /// spacings away) makes the parameter not identifiable (FittedParameter::alternative_value).
  /// Range > 0.
  double profile_level = 3.0;
  /// Outlier rejection, with a robust loss (loss != kNone: the data are declared to hold gross
  /// errors). After the robust fit, a point whose log-magnitude or phase residual exceeds this
  /// many robust standard deviations (1.4826 x the median absolute residual of that component)
  /// is an outlier; when there is one, the whole fit is repeated WITHOUT the loss on the other
  /// points, and that fit (its estimate, covariance, profiles and adequacy, all of clean
  /// points) is reported, with the outliers in FrequencyFitResult::outliers. Why: the robust
  /// loss with a fixed scale down-weights good points too and keeps a linear pull of the
  /// outliers; its likelihood-ratio set put a structure stiffness 7.7 sd (of its own sd) from the
  /// truth on one of 20 free-structure draws with 4 outliers (+9.5 dB, +46 deg), the clean-point
  /// fit 1.1 sd (worst over the 20 draws 2.7 sd; every outlier found, at z 50-65, no good point
  /// dropped). 5: a Gaussian point exceeds it with probability 6e-7 per component. Not applied
  /// without a robust loss: an isolated large residual next to a resonance narrower than the
  /// point spacing is a model error (a missing damper) as often as an outlier, and the adequacy
  /// verdict must see it. 0 disables. Range 0 or > 2.
  double outlier_threshold = 5.0;

  /// Called after every Ceres iteration (from a ceres::IterationCallback) and at every stage
  /// change, on the thread of FitFrequencyResponse; may be empty. It does not change the fit.
  /// An exception it throws does not cross Ceres: the solve is aborted and the exception is
  /// rethrown from FitFrequencyResponse.
  std::function<void(const FitProgress&)> progress;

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
  /// Half-width (in theta) of the fit's valley in a 1-D profile through the fit (fine grid of
  /// FrequencyFitOptions::profile_step, other parameters fixed): the grid points whose cost is
  /// within profile_level^2 / 2 residual variances of the fit's, divided by profile_level (a
  /// likelihood-ratio interval, which a non-quadratic valley needs: a mode next to a measured
  /// point makes the local curvature far sharper than the valley). When another parameter sits
  /// at a bound (or is locally undetermined) and re-fits with it pinned at its start value and
  /// beyond stay within the profile level, at least |move of this parameter| / profile_level
  /// (the partner of a pinned parameter is not determined better than that). Widened by the
  /// re-fitted profile (the others re-fitted with this one pinned; see the file comment).
  /// theta_sd = max(local, profile) is reported; above maximum_determined_sd the parameter is
  /// not identifiable (theta_sd +infinity, this field keeps the width found).
  double profile_theta_sd = 0.0;
  double local_theta_sd = std::numeric_limits<double>::infinity();  ///< from the covariance
  /// A value of the parameter in another valley of its profile (the others at the fit) whose
  /// cost is within the profile level of the fit's: the data cannot tell the two apart (e.g. a
  /// lightly damped mode that barely shows between sparse points), so the parameter is not
  /// identifiable although its local curvature is sharp. NaN when there is none.
  double alternative_value = std::numeric_limits<double>::quiet_NaN();
  bool identifiable = false;
  /// Within 1e-6 (relative in theta) of a bound: excluded from the identifiability analysis
  /// (never "determined"), sd +infinity.
  bool at_bound = false;
};

/// A combination of parameters the data determine although its members are not (see the file
/// comment): "J_m + 0.0026*M" (form kSum: coefficients c_i, value sum c_i p_i) or
/// "K_a^1 * K_b^1" (kProduct: exponents c_i, value prod p_i^c_i).
struct DeterminedCombination {
  enum class Form { kSum, kProduct };
  Form form = Form::kProduct;
  std::vector<std::string> parameters;
  std::vector<double> coefficients;  ///< sum: first coefficient 1; product: largest exponent 1
  std::string expression;
  double value = 0.0;
  double sd = 0.0;  ///< linearised, over the determined directions
  /// Cost increase (Ceres cost units) along the finite step of the sum and the product null
  /// curves: the smaller one chose the form.
  double sum_cost_change = 0.0, product_cost_change = 0.0;
};

/// A band where model and data disagree beyond the noise.
struct DisagreementBand {
  double low_hz = 0.0, high_hz = 0.0;
  double rms_magnitude_error_db = 0.0, rms_phase_error_deg = 0.0;
  double mean_square_magnitude = 0.0, mean_square_phase = 0.0;  ///< of z, unclipped
  std::string description;  ///< "2.1-2.6 Hz (13-16 rad/s): magnitude 1.2 dB RMS, ..."
};

/// Does the model explain the data? (see the file comment)
struct ModelAdequacy {
  bool adequate = false;
  bool noise_estimated = true;        ///< false when FrequencyFitOptions::noise_level was given
  double noise_level_magnitude = 0.0;  ///< sd of the weighted ln|.| residual used (>= floor)
  double noise_level_phase = 0.0;      ///< sd of the weighted phase residual used (rad, >= floor)
  double mean_square = 0.0;  ///< mean of min(z^2, 16) (z^2 with kNone) over all residuals
  double mean_square_limit = 0.0;      ///< the adequacy_threshold applied
  double worst_window_mean_square = 0.0;
  double worst_window_hz = 0.0;  ///< centre of the worst window
  /// Per-feature damping test (FrequencyFitOptions::resonance_test_level): narrow features of
  /// the fitted model tested, the largest score T (chi-square(1) units), the frequency of that
  /// feature (Hz) and the limit T had to stay below (0 when no feature was tested).
  int num_features = 0;
  double worst_feature_score = 0.0;
  double worst_feature_hz = 0.0;
  double feature_score_limit = 0.0;
  std::vector<DisagreementBand> bands;
  std::string description;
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

/// The overall verdict: both the optimizer and the model have to be right.
enum class FitStatus {
  kOk,             ///< converged, the model explains the data, no parameter at a bound
  kFitInadequate,  ///< converged, but the residual is far above the noise (ModelAdequacy)
  kAtBound,        ///< converged and adequate, but parameters sit at bounds (at_bound_parameters)
  kNoConvergence,  ///< the optimizer stopped on a budget
  kFailure,        ///< numerical failure
};
std::string ToString(FitStatus status);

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
  std::string band_description;  ///< "0.1-6 Hz (0.628-37.7 rad/s)"

  FitStatus status = FitStatus::kFailure;
  std::vector<std::string> at_bound_parameters;
  ModelAdequacy adequacy;
  std::vector<DeterminedCombination> combinations;
  int num_scan_rounds = 0;        ///< global-stage rounds run
  int num_cost_evaluations = 0;   ///< by the scans (double evaluations of the cost)
  int num_profile_refits = 0;     ///< pinned re-fits of the profile-likelihood checks
  /// Points rejected as outliers (FrequencyFitOptions::outlier_threshold), with their residuals
  /// at the robust fit; empty when none (the result is then that of the fit on all points).
  /// With outliers, `points`, the adequacy and every sd are of the fit on the other points.
  std::vector<PointResidual> outliers;

  /// The optimizer's verdict only (see status for the overall one).
  bool converged() const { return summary.termination == FitTermination::kConverged; }
  bool ok() const { return status == FitStatus::kOk; }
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
