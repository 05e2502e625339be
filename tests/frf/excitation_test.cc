// Excitation design: zero leakage and equal line amplitudes of multisines (analytic: the DFT of a
// whole period), crest factors (minimised <= Schroeder < random on average, over seeds and
// grids), the maximum-length PRBS's period and flat spectrum (|X_k|^2 = N + 1, a known property of
// m-sequences), and the chirp's band.
#include "frf/excitation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <set>

#include "frf/fft.h"

namespace frlq::frf {
namespace {

Eigen::VectorXcd Spectrum(const Eigen::VectorXd& x) {
  RealFft fft(static_cast<int>(x.size()));
  Eigen::VectorXcd X;
  fft.Transform(x, X);
  return X;
}

TEST(ExcitationTest, MultisineHasEqualLinesOnItsGridAndNothingElsewhere) {
  for (const FrequencyGrid grid : {FrequencyGrid::kLinear, FrequencyGrid::kLogarithmic}) {
    for (const MultisinePhases phases :
         {MultisinePhases::kSchroeder, MultisinePhases::kRandom, MultisinePhases::kMinimizedCrest}) {
      MultisineOptions o;
      o.sample_rate_hz = 1000.0;
      o.period_samples = 2048;
      o.band_min_hz = 2.0;
      o.band_max_hz = 150.0;
      o.grid = grid;
      o.line_step = 3;
      o.phases = phases;
      const Excitation e = MakeMultisine(o, 2.5, 3);
      ASSERT_EQ(e.samples.size(), 3 * 2048);
      EXPECT_NEAR(e.peak, 2.5, 1e-12);
      // Periods identical, so a whole number of them has no leakage.
      EXPECT_EQ((e.samples.segment(0, 2048) - e.samples.segment(4096, 2048)).cwiseAbs().maxCoeff(), 0.0);
      const Eigen::VectorXcd X = Spectrum(e.samples.head(2048));
      const std::set<int> bins(e.excited_bins.begin(), e.excited_bins.end());
      const double line = std::abs(X[e.excited_bins.front()]);
      for (Eigen::Index k = 0; k < X.size(); ++k) {
        if (bins.count(static_cast<int>(k))) {
          EXPECT_NEAR(std::abs(X[k]), line, 1e-9 * line) << k;
          const double f = k * 1000.0 / 2048;
          EXPECT_GE(f, 2.0 - 1e-9);
          EXPECT_LE(f, 150.0 + 1e-9);
        } else {
          EXPECT_LT(std::abs(X[k]), 1e-9 * line) << k;
        }
      }
      for (std::size_t i = 1; i < e.excited_bins.size(); ++i) {
        EXPECT_GT(e.excited_bins[i], e.excited_bins[i - 1]);
      }
    }
  }
}

TEST(ExcitationTest, MinimisedCrestFactorBeatsSchroederAndRandomPhases) {
  struct Case {
    FrequencyGrid grid;
    int step;
  };
  for (const Case c : {Case{FrequencyGrid::kLinear, 1}, Case{FrequencyGrid::kLinear, 2},
                       Case{FrequencyGrid::kLogarithmic, 1}}) {
    MultisineOptions o;
    o.sample_rate_hz = 1000.0;
    o.period_samples = 8192;
    o.band_min_hz = 0.2;
    o.band_max_hz = c.grid == FrequencyGrid::kLinear ? 20.0 : 200.0;
    o.grid = c.grid;
    o.line_step = c.step;
    o.points_per_decade = 25;
    o.phases = MultisinePhases::kSchroeder;
    const double schroeder = MakeMultisine(o, 1.0, 1).crest_factor();
    o.phases = MultisinePhases::kMinimizedCrest;
    const double minimized = MakeMultisine(o, 1.0, 1).crest_factor();
    o.phases = MultisinePhases::kRandom;
    double random = 0.0;
    for (int seed = 1; seed <= 20; ++seed) {
      o.seed = seed;
      random += MakeMultisine(o, 1.0, 1).crest_factor() / 20.0;
    }
    std::cout << (c.grid == FrequencyGrid::kLinear ? "linear" : "log") << " step " << c.step
              << ": crest factor minimised " << minimized << ", Schroeder " << schroeder
              << ", random (mean of 20) " << random << "\n";
    EXPECT_LE(minimized, schroeder + 1e-12);
    EXPECT_LT(minimized, random);
    // A sine alone has sqrt(2) = 1.414; sparse log grids cannot reach a dense grid's ~1.5.
    EXPECT_LT(minimized, c.grid == FrequencyGrid::kLinear ? 1.7 : 2.3);
  }
}

TEST(ExcitationTest, PrbsIsAMaximumLengthSequenceWithAFlatSpectrum) {
  for (int n = 2; n <= 16; ++n) {
    PrbsOptions o;
    o.register_bits = n;
    const Excitation e = MakePrbs(o, 1.0, 2);
    const int N = (1 << n) - 1;
    ASSERT_EQ(e.period_samples, N);
    // Balanced: 2^(n-1) ones and 2^(n-1) - 1 minus ones.
    EXPECT_NEAR(e.samples.head(N).sum(), 1.0, 1e-12) << n;
    // |X_k|^2 = N + 1 for every k != 0 (two-valued autocorrelation of an m-sequence).
    const Eigen::VectorXcd X = Spectrum(e.samples.head(N));
    for (Eigen::Index k = 1; k < X.size(); ++k) {
      ASSERT_NEAR(std::norm(X[k]), N + 1.0, 1e-8 * N) << "n " << n << " bin " << k;
    }
    EXPECT_EQ(static_cast<int>(e.excited_bins.size()), N / 2);
  }
}

TEST(ExcitationTest, ChirpPutsItsPowerInItsBand) {
  ChirpOptions o;
  o.sample_rate_hz = 1000.0;
  o.start_hz = 5.0;
  o.stop_hz = 100.0;
  o.duration_s = 20.0;
  for (const ChirpSweep sweep : {ChirpSweep::kLinear, ChirpSweep::kLogarithmic}) {
    o.sweep = sweep;
    const Excitation e = MakeChirp(o, 1.0, 1);
    const Eigen::VectorXcd X = Spectrum(e.samples);
    double inside = 0.0, total = 0.0;
    for (Eigen::Index k = 1; k < X.size(); ++k) {
      const double f = k * 1000.0 / e.period_samples;
      total += std::norm(X[k]);
      if (f >= 4.0 && f <= 101.0) inside += std::norm(X[k]);
    }
    EXPECT_GT(inside / total, 0.98);
    EXPECT_NEAR(e.peak, 1.0, 1e-3);
  }
}

}  // namespace
}  // namespace frlq::frf
