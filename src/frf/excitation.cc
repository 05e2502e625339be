#include "frf/excitation.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/input_error.h"
#include "frf/fft.h"

namespace frlq::frf {
namespace {

const double kPi = std::acos(-1.0);

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// One period from unit amplitudes and phases on `bins` (inverse FFT, N/2 scaling so that each
// bin is a cosine of amplitude 1).
Eigen::VectorXd Synthesize(InverseRealFft& ifft, const std::vector<int>& bins,
                           const std::vector<double>& phases) {
  const int N = ifft.size();
  Eigen::VectorXcd X = Eigen::VectorXcd::Zero(N / 2 + 1);
  for (std::size_t i = 0; i < bins.size(); ++i) X[bins[i]] = std::polar(N / 2.0, phases[i]);
  Eigen::VectorXd x;
  ifft.Transform(X, x);
  return x;
}

double Crest(const Eigen::VectorXd& x) {
  const double rms = std::sqrt(x.squaredNorm() / x.size());
  return rms > 0.0 ? x.cwiseAbs().maxCoeff() / rms : 0.0;
}

// Crest-factor minimisation by the L_p-norm method (Guillaume, Schoukens, Pintelon & Kollar,
// IEEE Trans. Instrum. Meas. 40(6), 1991): the peak is the limit p -> infinity of the L_p norm of
// the period, so J_p = ln ||x||_p is minimised over the phases for p = 4, 8, ..., 128 in turn,
// each stage starting from the last. The rms is fixed by the amplitudes, so J_p falls with the
// crest factor. Gradient: x_t = sum_i cos(w_i t + phi_i) gives dJ/dphi_i = -Im(e^{i phi_i}
// conj(G_i)) with G the DFT of dJ/dx_t, one FFT pair per evaluation. Steepest descent with an
// Armijo backtracking step (grown 1.5x after each success); the best crest factor seen is kept.
std::vector<double> MinimizeCrest(InverseRealFft& ifft, const std::vector<int>& bins,
                                  std::vector<double> phases, int iterations) {
  const int N = ifft.size();
  RealFft fft(N);
  const std::size_t K = bins.size();
  Eigen::VectorXcd G;
  Eigen::VectorXd g(N);
  std::vector<double> best_phases = phases;
  double best = Crest(Synthesize(ifft, bins, phases));
  const auto evaluate = [&](const std::vector<double>& ph, double p, std::vector<double>* gradient) {
    const Eigen::VectorXd x = Synthesize(ifft, bins, ph);
    const double peak = x.cwiseAbs().maxCoeff();
    double mean = 0.0;
    for (int t = 0; t < N; ++t) mean += std::pow(std::abs(x[t]) / peak, p);
    mean /= N;
    const double crest = Crest(x);
    if (crest < best) {
      best = crest;
      best_phases = ph;
    }
    if (gradient) {
      for (int t = 0; t < N; ++t) {
        const double a = std::abs(x[t]) / peak;
        g[t] = std::pow(a, p - 1.0) * (x[t] < 0.0 ? -1.0 : 1.0) / (peak * mean * N);
      }
      fft.Transform(g, G);
      gradient->resize(K);
      for (std::size_t i = 0; i < K; ++i) {
        (*gradient)[i] = -(std::polar(1.0, ph[i]) * std::conj(G[bins[i]])).imag();
      }
    }
    return std::log(peak) + std::log(mean) / p;
  };
  double step = 1.0;
  std::vector<double> gradient, trial(K), trial_gradient;
  for (double p = 4.0; p <= 128.0; p *= 2.0) {
    double J = evaluate(phases, p, &gradient);
    for (int it = 0; it < iterations; ++it) {
      double slope = 0.0;
      for (double v : gradient) slope += v * v;
      if (!(slope > 0.0)) break;
      bool moved = false;
      while (step > 1e-12) {
        for (std::size_t i = 0; i < K; ++i) trial[i] = phases[i] - step * gradient[i];
        const double J_trial = evaluate(trial, p, &trial_gradient);
        if (J_trial < J - 1e-4 * step * slope) {
          phases.swap(trial);
          gradient.swap(trial_gradient);
          J = J_trial;
          step *= 1.5;
          moved = true;
          break;
        }
        step *= 0.5;
      }
      if (!moved) break;
    }
  }
  for (double& ph : best_phases) ph = std::remainder(ph, 2.0 * kPi);
  return best_phases;
}

Excitation Finish(std::string kind, double fs, const Eigen::VectorXd& period, double peak,
                  int periods) {
  Require(peak > 0.0 && std::isfinite(peak), "excitation: peak must be > 0");
  Require(periods >= 1, "excitation: periods must be >= 1");
  Excitation e;
  e.kind = std::move(kind);
  e.sample_rate_hz = fs;
  e.period_samples = static_cast<int>(period.size());
  e.periods = periods;
  const double scale = peak / period.cwiseAbs().maxCoeff();
  e.samples.resize(period.size() * periods);
  for (int p = 0; p < periods; ++p) e.samples.segment(p * period.size(), period.size()) = scale * period;
  e.peak = e.samples.cwiseAbs().maxCoeff();
  e.rms = std::sqrt(e.samples.squaredNorm() / e.samples.size());
  return e;
}

}  // namespace

bool MultisineOptions::IsValid(std::string* error) const {
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return Fail(error, "sample_rate_hz: expected > 0");
  if (period_samples < 8) return Fail(error, "period_samples: expected >= 8");
  const double resolution = sample_rate_hz / period_samples;
  if (!(band_min_hz >= resolution * (1.0 - 1e-12))) {
    return Fail(error, "band_hz: lower edge " + std::to_string(band_min_hz) +
                           " Hz below the resolution fs / period_samples = " +
                           std::to_string(resolution) + " Hz");
  }
  if (!(band_max_hz > band_min_hz) || band_max_hz > sample_rate_hz / 2.0) {
    return Fail(error, "band_hz: expected lower < upper <= fs / 2 = " + std::to_string(sample_rate_hz / 2));
  }
  if (points_per_decade < 1) return Fail(error, "points_per_decade: expected >= 1");
  if (line_step < 1) return Fail(error, "line_step: expected >= 1");
  if (crest_iterations < 0) return Fail(error, "crest_iterations: expected >= 0");
  return true;
}

bool ChirpOptions::IsValid(std::string* error) const {
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return Fail(error, "sample_rate_hz: expected > 0");
  if (!(start_hz > 0.0) || !(stop_hz > start_hz) || stop_hz > sample_rate_hz / 2.0) {
    return Fail(error, "band_hz: expected 0 < start < stop <= fs / 2");
  }
  if (!(duration_s > 0.0) || duration_s * sample_rate_hz < 8 || duration_s * sample_rate_hz > 1e8) {
    return Fail(error, "duration_s: expected 8 to 1e8 samples at the sample rate");
  }
  return true;
}

bool PrbsOptions::IsValid(std::string* error) const {
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return Fail(error, "sample_rate_hz: expected > 0");
  if (register_bits < 2 || register_bits > 20) return Fail(error, "register_bits: expected 2 to 20");
  if (samples_per_bit < 1 || samples_per_bit > 1000) return Fail(error, "samples_per_bit: expected 1 to 1000");
  return true;
}

std::vector<int> MultisineBins(const MultisineOptions& o) {
  std::string error;
  Require(o.IsValid(&error), "MultisineBins: " + error);
  const double df = o.sample_rate_hz / o.period_samples;
  const int first = static_cast<int>(std::ceil(o.band_min_hz / df - 1e-9));
  const int last = std::min(o.period_samples / 2, static_cast<int>(std::floor(o.band_max_hz / df + 1e-9)));
  std::vector<int> bins;
  if (first > last) return bins;
  if (o.grid == FrequencyGrid::kLinear) {
    for (int k = first; k <= last; k += o.line_step) bins.push_back(k);
    return bins;
  }
  const double decades = std::log10(static_cast<double>(last) / first);
  const int count = static_cast<int>(std::floor(decades * o.points_per_decade)) + 1;
  for (int i = 0; i < count; ++i) {
    const int k = static_cast<int>(std::lround(first * std::pow(10.0, static_cast<double>(i) / o.points_per_decade)));
    if (k >= first && k <= last && (bins.empty() || k > bins.back())) bins.push_back(k);
  }
  return bins;
}

double MultisineCrestFactor(int period_samples, const std::vector<int>& bins,
                            const std::vector<double>& phases) {
  InverseRealFft ifft(period_samples);
  return Crest(Synthesize(ifft, bins, phases));
}

Excitation MakeMultisine(const MultisineOptions& o, double peak, int periods) {
  const std::vector<int> bins = MultisineBins(o);
  Require(!bins.empty(), "MakeMultisine: the band holds no DFT bin");
  const int N = o.period_samples;
  const std::size_t K = bins.size();
  std::vector<double> phases(K, 0.0);
  if (o.phases == MultisinePhases::kRandom) {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> uniform(0.0, 2.0 * kPi);
    for (double& p : phases) p = uniform(rng);
  } else {
    // Generalised Schroeder phases for equal powers p_l = 1/K.
    double sum_k = 0.0;  // sum_{l<i} k_l
    for (std::size_t i = 0; i < K; ++i) {
      phases[i] = std::remainder(-2.0 * kPi * (static_cast<double>(i) * bins[i] - sum_k) / K, 2.0 * kPi);
      sum_k += bins[i];
    }
  }
  InverseRealFft ifft(N);
  Eigen::VectorXd x = Synthesize(ifft, bins, phases);
  if (o.phases == MultisinePhases::kMinimizedCrest && K > 1) {
    phases = MinimizeCrest(ifft, bins, phases, o.crest_iterations);
    x = Synthesize(ifft, bins, phases);
  }
  Excitation e = Finish("multisine", o.sample_rate_hz, x, peak, periods);
  e.excited_bins = bins;
  e.phases_rad = phases;
  return e;
}

Excitation MakeChirp(const ChirpOptions& o, double peak, int periods) {
  std::string error;
  Require(o.IsValid(&error), "MakeChirp: " + error);
  const int N = static_cast<int>(std::lround(o.duration_s * o.sample_rate_hz));
  const double T = N / o.sample_rate_hz;
  Eigen::VectorXd x(N);
  for (int t = 0; t < N; ++t) {
    const double time = t / o.sample_rate_hz;
    double phase;
    if (o.sweep == ChirpSweep::kLinear) {
      phase = 2.0 * kPi * (o.start_hz * time + 0.5 * (o.stop_hz - o.start_hz) * time * time / T);
    } else {
      const double rate = std::log(o.stop_hz / o.start_hz) / T;
      phase = 2.0 * kPi * o.start_hz * (std::exp(rate * time) - 1.0) / rate;
    }
    x[t] = std::sin(phase);
  }
  return Finish("chirp", o.sample_rate_hz, x, peak, periods);
}

Excitation MakePrbs(const PrbsOptions& o, double peak, int periods) {
  std::string error;
  Require(o.IsValid(&error), "MakePrbs: " + error);
  // Taps of maximum-length Fibonacci LFSRs (Xilinx XAPP052, table 3), bit numbers 1..n.
  static const std::vector<std::vector<int>> kTaps = {
      {}, {}, {2, 1}, {3, 2}, {4, 3}, {5, 3}, {6, 5}, {7, 6}, {8, 6, 5, 4}, {9, 5}, {10, 7},
      {11, 9}, {12, 6, 4, 1}, {13, 4, 3, 1}, {14, 5, 3, 1}, {15, 14}, {16, 15, 13, 4}, {17, 14},
      {18, 11}, {19, 6, 2, 1}, {20, 17}};
  const int n = o.register_bits;
  const int bits = (1 << n) - 1;
  std::uint32_t state = 1;
  Eigen::VectorXd x(static_cast<Eigen::Index>(bits) * o.samples_per_bit);
  for (int b = 0; b < bits; ++b) {
    const double level = (state & 1u) ? 1.0 : -1.0;
    x.segment(static_cast<Eigen::Index>(b) * o.samples_per_bit, o.samples_per_bit).setConstant(level);
    std::uint32_t feedback = 0;
    for (int tap : kTaps[n]) feedback ^= (state >> (n - tap)) & 1u;
    state = (state >> 1) | (feedback << (n - 1));
  }
  Excitation e = Finish("prbs", o.sample_rate_hz, x, peak, periods);
  RealFft fft(e.period_samples);
  Eigen::VectorXcd X;
  fft.Transform(x, X);
  const double largest = X.segment(1, X.size() - 1).cwiseAbs2().maxCoeff();
  for (Eigen::Index k = 1; k < X.size(); ++k) {
    if (std::norm(X[k]) > 1e-8 * largest) e.excited_bins.push_back(static_cast<int>(k));
  }
  return e;
}

nlohmann::json Excitation::ToJson() const {
  nlohmann::json j;
  j["schema"] = "frlq.excitation";
  j["schema_version"] = 1;
  j["kind"] = kind;
  j["sample_rate_hz"] = sample_rate_hz;
  j["period_samples"] = period_samples;
  j["periods"] = periods;
  j["samples"] = samples.size();
  j["duration_s"] = samples.size() / sample_rate_hz;
  j["peak"] = peak;
  j["rms"] = rms;
  j["crest_factor"] = crest_factor();
  j["frequency_resolution_hz"] = sample_rate_hz / period_samples;
  j["excited_bins"] = excited_bins;
  std::vector<double> f;
  for (int k : excited_bins) f.push_back(k * sample_rate_hz / period_samples);
  j["excited_frequencies_hz"] = f;
  if (!phases_rad.empty()) j["phases_rad"] = phases_rad;
  return j;
}

}  // namespace frlq::frf
