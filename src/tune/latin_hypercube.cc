#include "tune/latin_hypercube.h"

#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/input_error.h"

namespace frlq {
namespace {

// Uniform in [0, 1) on a 2^-32 lattice: stratum + u is then exact for every stratum below 2^20,
// and (stratum + u) / N stays inside its stratum after rounding (with 53-bit u, 1000 + u could
// round to 1001). 2^-32 of a stratum is far below any design resolution.
double Uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 32) * (1.0 / 4294967296.0);
}

// Uniform integer in [0, bound) without modulo bias (rejection of the short top range).
std::uint64_t Below(std::mt19937_64& rng, std::uint64_t bound) {
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % bound);
  std::uint64_t r = rng();
  while (r >= limit) r = rng();
  return r % bound;
}

}  // namespace

Eigen::MatrixXd LatinHypercubeSample(int dimension, int count, std::uint64_t seed) {
  Require(dimension >= 1 && count >= 1 && count <= (1 << 20),
          "LatinHypercubeSample: dimension = " + std::to_string(dimension) + " and count = " +
              std::to_string(count) + ", expected dimension >= 1 and count in [1, 2^20]");
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd sample(dimension, count);
  std::vector<int> strata(count);
  for (int row = 0; row < dimension; ++row) {
    std::iota(strata.begin(), strata.end(), 0);
    // Fisher-Yates, drawn from the raw generator output (reproducible everywhere).
    for (int i = count - 1; i > 0; --i) {
      const auto j = static_cast<int>(Below(rng, static_cast<std::uint64_t>(i) + 1));
      std::swap(strata[i], strata[j]);
    }
    for (int k = 0; k < count; ++k) {
      sample(row, k) = (strata[k] + Uniform(rng)) / count;
    }
  }
  return sample;
}

}  // namespace frlq
