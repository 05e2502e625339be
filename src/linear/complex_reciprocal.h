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
/// When |b|² is safely inside the normal range (|b| between ~1e-145 and ~1e145, every frequency
/// of a margin grid away from an exact pole), 1/b = conj(b)/|b|² with one division instead of
/// Smith's three (the same accuracy, a few ulps: no cancellation, |b|² is a sum of squares).
inline std::complex<double> ComplexReciprocal(std::complex<double> b) {
  const double c = b.real(), d = b.imag();
  const double squared = c * c + d * d;
  if (squared > 1e-290 && squared < 1e290) {
    const double inverse = 1.0 / squared;
    return {c * inverse, -d * inverse};
  }
  if (std::abs(c) >= std::abs(d)) {
    const double r = d / c, denominator = c + d * r;
    return {1.0 / denominator, -r / denominator};
  }
  const double r = c / d, denominator = c * r + d;
  return {r / denominator, -1.0 / denominator};
}

}  // namespace frlq
