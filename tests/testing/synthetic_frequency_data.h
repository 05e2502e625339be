// Shared test helper: seeded synthetic frequency-response data of a model at known parameters.
//
// H_k = H(j omega_k; truth) * (1 + e_re + j e_im), e ~ N(0, noise_fraction) (multiplicative
// complex noise, equal sd in ln|H| and arg H), then `num_outliers` points (evenly spread,
// deterministic) multiplied by 3 e^{j 0.8} (+9.5 dB, +46 deg), the gross errors of a bad average.
#pragma once

#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "identify/frequency_data.h"
#include "identify/frequency_model.h"

namespace frlq::testing {

/// n log-spaced frequencies (rad/s) from low_hz to high_hz.
inline std::vector<double> LogSpacedOmega(double low_hz, double high_hz, int n) {
  std::vector<double> omega;
  for (int k = 0; k < n; ++k) {
    omega.push_back(2.0 * std::numbers::pi * low_hz *
                    std::pow(high_hz / low_hz, static_cast<double>(k) / (n - 1)));
  }
  return omega;
}

inline FrequencyData MakeSyntheticData(const FrequencyResponseModel& model,
                                       const std::vector<double>& truth,
                                       const std::vector<double>& omega, double noise_fraction,
                                       int num_outliers, std::uint64_t seed) {
  const std::vector<Complex<double>> h = model.Evaluate(truth, omega);
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::complex<double>> response;
  for (const auto& value : h) {
    const double e_re = noise_fraction * normal(generator);
    const double e_im = noise_fraction * normal(generator);
    response.push_back(std::complex<double>(value.re, value.im) *
                       std::complex<double>(1.0 + e_re, e_im));
  }
  for (int i = 0; i < num_outliers; ++i) {
    const std::size_t k = (2 * i + 1) * omega.size() / (2 * num_outliers);
    response[k] *= std::polar(3.0, 0.8);
  }
  return MakeFrequencyData(omega, response, {}, "synthetic");
}

}  // namespace frlq::testing
