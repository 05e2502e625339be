// 1 / b for a complex b, inline.
#pragma once

#include <cmath>
#include <complex>

namespace frlq {

/// 1 / b by Smith's algorithm (scaled by the larger of |Re b|, |Im b|, so no intermediate
/// overflows or underflows for finite b): what libgcc's __divdc3 computes for a finite, nonzero
/// b, without the library call and the C99 Annex G recovery of infinities and NaNs (b = 0 gives
/// inf/NaN here too, as at an exact pole). Used in the frequency-response loops of margin
/// refinement, where the __divdc3 calls took 22 % of an evaluation with margins (perf,
/// control_evaluation_benchmark raw/sampled_data/margins).
inline std::complex<double> ComplexReciprocal(std::complex<double> b) {
  const double c = b.real(), d = b.imag();
  if (std::abs(c) >= std::abs(d)) {
    const double r = d / c, denominator = c + d * r;
    return {1.0 / denominator, -r / denominator};
  }
  const double r = c / d, denominator = c * r + d;
  return {r / denominator, -1.0 / denominator};
}

}  // namespace frlq
