// Welch-averaged auto- and cross-spectral densities of several sampled channels.
//
// Conventions are scipy.signal.csd's (scipy 1.10; tests/frf/spectral_density_test.cc runs scipy on
// the same data and agrees to 1e-10 relative): segments of L = segment_samples samples start every
// L - overlap_samples samples (trailing samples that do not fill a segment are dropped); each
// segment is detrended (mean removed, or not), multiplied by the window w and transformed,
// X_k = sum_t w_t x_t exp(-2 pi i k t / L); the one-sided density of channels a, b is
//   P_ab(f_k) = c_k * mean over segments of conj(X_a,k) X_b,k / (fs * sum_t w_t^2),
// c_k = 1 at DC and (L even) at Nyquist, 2 elsewhere; f_k = k fs / L, k = 0..L/2. Units: (unit of
// a)(unit of b)/Hz. P_aa is real and equals scipy.signal.welch.
//
// Averages of overlapping segments are correlated; effective_averages is Welch's (1967) count
//   n_eff = K / (1 + 2 sum_{j=1}^{K-1} (1 - j/K) rho_j^2),
//   rho_j = sum_t w_t w_{t+jD} / sum_t w_t^2 (D the segment step),
// the number of independent averages with the same variance, used for confidence intervals.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "frf/window.h"

namespace frlq::frf {

enum class Detrend { kNone, kConstant };

struct WelchOptions {
  /// Sampling rate, Hz. > 0 and finite.
  double sample_rate_hz = 1000.0;
  /// Segment length L, samples. >= 8; the frequency resolution is fs / L. 1024 resolves 1 Hz at
  /// 1 kHz with ~50 averages from a minute of log.
  int segment_samples = 1024;
  /// Overlap between consecutive segments, samples, in [0, L). L/2 (with a Hann window) recovers
  /// most of the information the window discards; -1 means L/2.
  int overlap_samples = -1;
  WindowKind window = WindowKind::kHann;
  /// Mean removal per segment (scipy's default "constant").
  Detrend detrend = Detrend::kConstant;

  int EffectiveOverlap() const { return overlap_samples < 0 ? segment_samples / 2 : overlap_samples; }
  /// False (with a message naming the field and value) when a field is out of range.
  bool IsValid(std::string* error) const;
};

struct CrossSpectra {
  Eigen::VectorXd frequency_hz;  ///< L/2 + 1 bins, 0 .. fs/2
  int num_channels = 0;
  int num_segments = 0;
  double effective_averages = 0.0;  ///< Welch's n_eff (see the file comment), <= num_segments
  /// density[a * num_channels + b] = P_ab, one value per bin.
  std::vector<Eigen::VectorXcd> density;

  const Eigen::VectorXcd& P(int a, int b) const { return density[a * num_channels + b]; }
};

/// Spectra of the columns of `channels` (rows = samples, all channels the same length >= L).
/// Throws ContractError when options are invalid or the record is shorter than one segment.
CrossSpectra EstimateCrossSpectra(const Eigen::Ref<const Eigen::MatrixXd>& channels,
                                  const WelchOptions& options);

/// Welch's effective number of averages of `num_segments` windowed segments `step` samples apart.
double EffectiveAverages(const Eigen::VectorXd& window, int step, int num_segments);

}  // namespace frlq::frf
