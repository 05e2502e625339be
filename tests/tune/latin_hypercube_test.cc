// Tests of the Latin-hypercube sample: the stratification property on random (dimension, count,
// seed) draws, the analytic bound on the coordinate means, reproducibility, refusals.
#include "tune/latin_hypercube.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/input_error.h"

namespace frlq {
namespace {

TEST(LatinHypercubeTest, EveryStratumOfEveryAxisHoldsExactlyOnePoint) {
  std::mt19937_64 rng(20261217);
  for (int draw = 0; draw < 20; ++draw) {
    const int d = 1 + static_cast<int>(rng() % 6);
    const int n = 1 + static_cast<int>(rng() % 3000);
    const std::uint64_t seed = rng();
    const Eigen::MatrixXd s = LatinHypercubeSample(d, n, seed);
    ASSERT_EQ(s.rows(), d);
    ASSERT_EQ(s.cols(), n);
    for (int row = 0; row < d; ++row) {
      std::vector<int> count(n, 0);
      for (int k = 0; k < n; ++k) {
        ASSERT_GE(s(row, k), 0.0);
        ASSERT_LT(s(row, k), 1.0);
        ++count[static_cast<int>(std::floor(n * s(row, k)))];
      }
      for (int c : count) ASSERT_EQ(c, 1) << "d=" << d << " n=" << n << " row " << row;
    }
  }
}

TEST(LatinHypercubeTest, CoordinateMeansLieWithinHalfAStratumOfOneHalf) {
  // Analytic: the stratum centres average to exactly 1/2 and each point is within 1/(2N) of its
  // centre, so every coordinate mean is within 1/(2N) of 1/2 (a plain uniform sample would be
  // within about 1/sqrt(12 N) only).
  std::mt19937_64 rng(7);
  for (int draw = 0; draw < 20; ++draw) {
    const int n = 2 + static_cast<int>(rng() % 500);
    const Eigen::MatrixXd s = LatinHypercubeSample(3, n, rng());
    for (int row = 0; row < 3; ++row) {
      EXPECT_LE(std::abs(s.row(row).mean() - 0.5), 0.5 / n + 1e-15);
    }
  }
}

TEST(LatinHypercubeTest, SameSeedSameSampleOtherSeedOtherSample) {
  const Eigen::MatrixXd a = LatinHypercubeSample(4, 256, 11);
  const Eigen::MatrixXd b = LatinHypercubeSample(4, 256, 11);
  const Eigen::MatrixXd c = LatinHypercubeSample(4, 256, 12);
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((a - c).cwiseAbs().maxCoeff(), 0.1);
  // The axes are paired by independent permutations: not all axes in the same order.
  EXPECT_GT((a.row(0) - a.row(1)).cwiseAbs().maxCoeff(), 0.1);
}

TEST(LatinHypercubeTest, RefusesEmptySamples) {
  EXPECT_THROW(LatinHypercubeSample(0, 10, 1), ContractError);
  EXPECT_THROW(LatinHypercubeSample(2, 0, 1), ContractError);
  EXPECT_THROW(LatinHypercubeSample(2, -5, 1), ContractError);
}

}  // namespace
}  // namespace frlq
