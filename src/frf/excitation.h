// Excitation signals for frequency-response measurements, sampled at the servo rate.
//
// Multisine: a sum of cosines on DFT bins of one period of N samples, x_t = sum_i A cos(2 pi k_i t
// / N + phi_i), so that every period is identical and a whole number of periods has no leakage.
// The bins lie in a band on a linear grid (every line_step-th bin) or a logarithmic one
// (points_per_decade, rounded to bins, duplicates dropped). Phases: Schroeder's (generalised to
// any bin set, phi_i = -2 pi sum_{l<i} (k_i - k_l) / K for equal amplitudes; Schroeder 1970),
// random (uniform, seeded), or minimised crest factor: Schroeder's start improved by the L_p-norm
// method (Guillaume et al. 1991): ln ||x||_p minimised over the phases by steepest descent for
// p = 4, 8, ..., 128 (the peak is the limit p -> infinity); the best crest factor seen is kept.
// Chirp: a swept sine from f0 to f1 over one period (linear or logarithmic sweep), repeated.
// PRBS: a maximum-length binary sequence from a Fibonacci LFSR of n bits (period 2^n - 1 bits,
// each held samples_per_bit samples), levels +-peak; its spectrum is flat up to fs / (2 spb).
//
// Every signal is scaled to the requested peak |x| (command units), which the caller bounds by
// the problem's command limit.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace frlq::frf {

enum class FrequencyGrid { kLinear, kLogarithmic };
enum class MultisinePhases { kSchroeder, kRandom, kMinimizedCrest };
enum class ChirpSweep { kLinear, kLogarithmic };

struct MultisineOptions {
  double sample_rate_hz = 1000.0;  ///< > 0
  /// Samples per period N (>= 8); the frequency resolution is fs / N.
  int period_samples = 4096;
  /// Excited band, Hz: fs/N <= min < max <= fs/2.
  double band_min_hz = 1.0;
  double band_max_hz = 100.0;
  FrequencyGrid grid = FrequencyGrid::kLogarithmic;
  /// Logarithmic grid density (before rounding to bins; fewer lines where bins are sparse). >= 1.
  int points_per_decade = 20;
  /// Linear grid: every line_step-th bin from the band's first. >= 1.
  int line_step = 1;
  MultisinePhases phases = MultisinePhases::kMinimizedCrest;
  /// Descent iterations per L_p stage (6 stages) of the crest-factor minimisation. >= 0; 100
  /// takes a flat linear-grid multisine from Schroeder's ~1.8 to ~1.5 and a sparse log grid
  /// from ~3.7 to ~2.1, in well under a second for 8192-sample periods.
  int crest_iterations = 100;
  std::uint64_t seed = 1;  ///< random phases
  bool IsValid(std::string* error) const;
};

struct ChirpOptions {
  double sample_rate_hz = 1000.0;
  double start_hz = 1.0;   ///< > 0
  double stop_hz = 100.0;  ///< > start, <= fs/2
  double duration_s = 10.0;  ///< one sweep (= one period), > 0
  ChirpSweep sweep = ChirpSweep::kLogarithmic;
  bool IsValid(std::string* error) const;
};

struct PrbsOptions {
  double sample_rate_hz = 1000.0;
  int register_bits = 10;   ///< n in [2, 20]: period 2^n - 1 bits
  int samples_per_bit = 1;  ///< >= 1
  bool IsValid(std::string* error) const;
};

struct Excitation {
  std::string kind;  ///< "multisine", "chirp", "prbs"
  double sample_rate_hz = 0.0;
  int period_samples = 0;
  int periods = 0;
  Eigen::VectorXd samples;        ///< periods * period_samples values, command units
  std::vector<int> excited_bins;  ///< DFT bins of one period carrying power (multisine, prbs)
  std::vector<double> phases_rad;  ///< multisine: phase per excited bin
  double peak = 0.0, rms = 0.0;
  double crest_factor() const { return rms > 0.0 ? peak / rms : 0.0; }
  /// Description for excitation.json (schema frlq.excitation v1; docs/results.md).
  nlohmann::json ToJson() const;
};

/// Bins of a multisine's grid (sorted, unique); ContractError when the options are invalid,
/// InputError-free (the caller validates). Empty when the band holds no bin.
std::vector<int> MultisineBins(const MultisineOptions& options);

/// Crest factor (peak / rms) of one period with unit amplitudes on `bins` and phases `phases`.
double MultisineCrestFactor(int period_samples, const std::vector<int>& bins,
                            const std::vector<double>& phases);

/// The signals, scaled to `peak` (> 0) and repeated `periods` (>= 1) times. ContractError on
/// invalid options (use IsValid first for input errors).
Excitation MakeMultisine(const MultisineOptions& options, double peak, int periods);
Excitation MakeChirp(const ChirpOptions& options, double peak, int periods);
Excitation MakePrbs(const PrbsOptions& options, double peak, int periods);

}  // namespace frlq::frf
