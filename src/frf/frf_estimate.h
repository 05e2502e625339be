// Frequency-response function (FRF) estimates from sampled input/output records, with coherence,
// a standard deviation and a confidence disc per frequency.
//
// Non-periodic excitation (noise, chirps), Welch-averaged spectra (spectral_density.h), P_ab =
// E[conj(A) B]:
//   H1        = P_uy / P_uu   unbiased for noise on the output only (the usual choice)
//   H2        = P_yy / P_yu   unbiased for noise on the input only
//   indirect  = P_ry / P_ru   closed loop: the reference r (the excitation, known exactly) to the
//                             plant output over r to the plant input, T_ry / T_ru. Measurement
//                             noise that the loop feeds back into u is uncorrelated with r, so it
//                             averages out; the direct H1 from u to y is biased towards -1/C there.
// Coherence gamma^2 = |P_uy|^2 / (P_uu P_yy) (indirect: of r and y). Standard deviation of the
// complex estimate (E|H^ - H|^2)^(1/2), from the regression of y on u over n = effective averages
// (Bendat & Piersol, Random Data, 4th ed., sec. 9.2):
//   sd = |H| sqrt((1 - gamma^2) / ((n - 1) gamma^2))
//   indirect: sd^2 = P_rr P_ee / ((n - 1) |P_ru|^2), P_ee the density of y - H u.
// Confidence disc: |H^ - H| <= r with r^2 = F_{2, 2n-2; 1-level} sd^2 (B&P eq. 9.109 with 2 n_d
// degrees of freedom), F's upper quantile in closed form (m/2) ((1-level)^(-2/m) - 1), m = 2n-2.
// It is exact for Gaussian output noise, independent bins and negligible leakage; window leakage
// (a bias) is not in it, so choose segments long against the system's time constants.
//
// Periodic excitation (multisines, PRBS) recorded over P >= 2 whole periods, transients
// discarded: per period p the rectangular-window DFT U_p, Y_p (exact, no leakage); on each excited
// bin the estimate is mean(Y_p) / mean(U_p) (the errors-in-variables estimate, which in closed loop
// equals the indirect estimate because the reference is the same every period). Its noise variance
// (Pintelon & Schoukens, System Identification, 2nd ed., sec. 2.6) is
//   s_n^2 = |G|^2 / P (s_Y^2/|Y|^2 + s_U^2/|U|^2 - 2 Re(s_YU / (Y conj U)))
// from the sample (co)variances s over the periods. With M >= 2 records (experiments, ideally
// with independent random phases) the estimates are averaged; their spread s_t^2 (sample variance
// of the mean) contains noise and stochastic nonlinear distortions, s_nl^2 = max(0, s_t^2 - s_n^2)
// (the "robust method"), and the disc uses s_t with 2(M-1) degrees of freedom; with M = 1 it
// uses s_n with 2(P-1). Non-excited bins inside the band detect nonlinear distortion: their output
// power over the noise variance (1 for a linear system) is reported.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "frf/spectral_density.h"

namespace frlq::frf {

enum class FrfEstimator { kH1, kH2, kIndirect, kPeriodic };
/// "h1", "h2", "indirect", "periodic".
const char* ToString(FrfEstimator estimator);

enum class FrfStatus {
  kOk,
  /// Periodic: some bins declared excited had no input at all and were dropped. (Welch bins
  /// without input power are dropped and counted in dropped_bins without this status.)
  kNoExcitation,
};
const char* ToString(FrfStatus status);

struct FrfEstimate {
  FrfEstimator estimator = FrfEstimator::kH1;
  FrfStatus status = FrfStatus::kOk;
  double confidence_level = 0.95;
  /// Effective number of averages behind each point (Welch's n_eff; periodic: P, or M records).
  double averages = 0.0;
  /// Degrees of freedom of the F quantile (2 n - 2).
  double degrees_of_freedom = 0.0;
  Eigen::VectorXd frequency_hz;
  Eigen::VectorXcd response;
  Eigen::VectorXd coherence;  ///< gamma^2 in [0, 1]; periodic: 1 / (1 + (n-1) sd^2 / |H|^2)
  Eigen::VectorXd sd;         ///< (E|H^ - H|^2)^(1/2), response units
  Eigen::VectorXd ci_radius;  ///< radius of the confidence disc at confidence_level
  /// Periodic only (empty otherwise): noise and nonlinear-distortion sd of the estimate.
  Eigen::VectorXd noise_sd, nonlinear_sd;
  /// Periodic only: output power at non-excited bins inside the band over its noise variance
  /// (about 1 for a linear system; NaN when every bin is excited or P < 2).
  double nonexcited_power_to_noise = std::numeric_limits<double>::quiet_NaN();
  int dropped_bins = 0;

  Eigen::Index size() const { return frequency_hz.size(); }
  /// Weight for identification's logarithmic residuals, 1 / sd(ln |H|) = sqrt(2) |H| / sd.
  Eigen::VectorXd LogWeights() const;
  std::string BriefReport() const;
};

/// Upper quantile F_{2,m}(alpha): P(F > x) = alpha, x = (m/2)(alpha^(-2/m) - 1); m > 0.
double FisherTwoQuantile(double m, double alpha);

struct FrfOptions {
  WelchOptions welch;
  /// Confidence level of the discs, in (0, 1). 0.95: the usual.
  double confidence_level = 0.95;
  /// Keep only bins with frequency in [band_min_hz, band_max_hz] (DC is never kept).
  double band_min_hz = 0.0;
  double band_max_hz = std::numeric_limits<double>::infinity();
  bool IsValid(std::string* error) const;
};

/// H1 or H2 (estimator kH1 / kH2) from input u and output y (same length). ContractError on
/// invalid options, unequal lengths or too short records.
FrfEstimate EstimateFrf(const Eigen::Ref<const Eigen::VectorXd>& u,
                        const Eigen::Ref<const Eigen::VectorXd>& y, FrfEstimator estimator,
                        const FrfOptions& options);

/// Closed-loop indirect estimate T_ry / T_ru from reference r, plant input u and output y.
FrfEstimate EstimateFrfIndirect(const Eigen::Ref<const Eigen::VectorXd>& r,
                                const Eigen::Ref<const Eigen::VectorXd>& u,
                                const Eigen::Ref<const Eigen::VectorXd>& y,
                                const FrfOptions& options);

/// One periodic record: u, y and, optionally (size 0 otherwise), the reference r. The
/// reference is only used to find the excited bins.
struct PeriodicRecord {
  Eigen::VectorXd u, y, r;
};

struct PeriodicOptions {
  double sample_rate_hz = 1000.0;  ///< > 0
  int period_samples = 0;          ///< N >= 4
  /// Whole periods discarded at the start of each record (transient). >= 0. 1 is enough when
  /// the slowest closed-loop time constant is shorter than a period.
  int transient_periods = 1;
  /// DFT bins (1 .. N/2) that carry excitation; empty: those where the period-averaged reference
  /// (or, without a reference, the input) has more than 1e-8 of the largest bin's power.
  std::vector<int> excited_bins;
  double confidence_level = 0.95;
  double band_min_hz = 0.0;
  double band_max_hz = std::numeric_limits<double>::infinity();
  bool IsValid(std::string* error) const;
};

/// Periodic estimate from M >= 1 records (see the file comment). ContractError on invalid options
/// or a record with fewer than 2 periods after the transient.
FrfEstimate EstimateFrfPeriodic(const std::vector<PeriodicRecord>& records,
                                const PeriodicOptions& options);

/// Divides the estimate (and its sd and disc radius, by the modulus) by the zero-order hold's
/// response at sample rate fs, (1 - exp(-i w T)) / (i w T) = exp(-i w T / 2) sinc(f T): what
/// turns the FRF of a plant sampled behind a DAC into an estimate of the continuous plant's
/// G(i w). Exact up to aliasing: the neglected terms are G(i (w - k w_s)), relative size about
/// (f / (fs - f))^(r+1) for a plant rolling off as f^-r, so keep f well below fs / 2 (1.5e-4 at
/// f = fs / 20 for r = 2).
FrfEstimate RemoveZeroOrderHold(FrfEstimate estimate, double sample_rate_hz);

}  // namespace frlq::frf
