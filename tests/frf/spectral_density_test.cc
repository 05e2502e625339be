// Welch spectra: Parseval on the rectangular window (analytic), white-noise level (property over
// seeds), and agreement with scipy.signal.welch / csd / coherence run on the same data
// (reference: scipy 1.10 via /usr/bin/python3 tests/frf/scipy_reference.py; skipped only when
// scipy cannot be imported).
#include "frf/spectral_density.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>

namespace frlq::frf {
namespace {

// scipy computes in float64 with a different summation order; 1e-10 relative to the largest
// density leaves five orders of magnitude above rounding.
constexpr double kScipyTolerance = 1e-10;

Eigen::MatrixXd RandomChannels(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd x(n, 2);
  double state = 0.0;
  for (int t = 0; t < n; ++t) {
    x(t, 0) = normal(rng) + 0.3;  // an offset, so that detrending matters
    state = 0.9 * state + 0.5 * x(t, 0);
    x(t, 1) = state + 0.1 * normal(rng) + 0.01 * t / n;
  }
  return x;
}

TEST(SpectralDensityTest, ParsevalHoldsForTheRectangularWindow) {
  const Eigen::MatrixXd x = RandomChannels(4096, 3);
  WelchOptions o;
  o.sample_rate_hz = 250.0;
  o.segment_samples = 512;
  o.overlap_samples = 0;
  o.window = WindowKind::kRectangular;
  o.detrend = Detrend::kNone;
  const CrossSpectra s = EstimateCrossSpectra(x, o);
  ASSERT_EQ(s.num_segments, 8);
  EXPECT_DOUBLE_EQ(s.effective_averages, 8.0);
  const double df = o.sample_rate_hz / o.segment_samples;
  const double power = s.P(0, 0).real().sum() * df;
  const double mean_square = x.col(0).squaredNorm() / x.rows();
  EXPECT_NEAR(power, mean_square, 1e-12 * mean_square);
}

TEST(SpectralDensityTest, WhiteNoiseLevelIsTwoSigmaSquaredOverFsOverSeeds) {
  for (unsigned seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 2.0);
    Eigen::MatrixXd x(1 << 16, 1);
    for (Eigen::Index t = 0; t < x.rows(); ++t) x(t, 0) = normal(rng);
    WelchOptions o;
    o.sample_rate_hz = 1000.0;
    const CrossSpectra s = EstimateCrossSpectra(x, o);
    const double level = s.P(0, 0).real().segment(1, 510).mean();
    // 510 bins x ~100 effective averages: relative sd ~ 1/sqrt(5e4) = 0.45 %; 3 % is > 6 sd.
    EXPECT_NEAR(level, 2.0 * 4.0 / 1000.0, 0.03 * 8.0 / 1000.0) << "seed " << seed;
  }
}

TEST(SpectralDensityTest, EffectiveAveragesOfHannHalfOverlap) {
  // Welch (1967): 50 % overlapped Hann segments, rho_1 = 1/6, so n_eff = K / (1 + 2 (1-1/K)/36).
  const Eigen::VectorXd w = MakeWindow(WindowKind::kHann, 1024);
  const int K = 99;
  EXPECT_NEAR(EffectiveAverages(w, 512, K), K / (1.0 + 2.0 * (1.0 - 1.0 / K) / 36.0), 1e-9);
}

struct ScipyCase {
  WindowKind window;
  int segment, overlap;
  Detrend detrend;
};

TEST(SpectralDensityTest, MatchesScipyCsdWelchAndCoherence) {
  const std::string script = std::string(FRLQ_SOURCE_DIR) + "/tests/frf/scipy_reference.py";
  const auto dir = std::filesystem::temp_directory_path() /
                   ("frlq_frf_scipy_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const Eigen::MatrixXd x = RandomChannels(20011, 11);
  {
    std::ofstream out(dir / "in.csv");
    out << std::setprecision(17);
    for (Eigen::Index t = 0; t < x.rows(); ++t) out << x(t, 0) << "," << x(t, 1) << "\n";
  }
  const double fs = 512.0;
  const std::vector<ScipyCase> cases = {
      {WindowKind::kHann, 1024, 512, Detrend::kConstant},
      {WindowKind::kHann, 1000, 0, Detrend::kNone},
      {WindowKind::kHamming, 777, 300, Detrend::kConstant},
      {WindowKind::kBlackman, 2048, 1536, Detrend::kConstant},
      {WindowKind::kFlatTop, 512, 256, Detrend::kNone},
      {WindowKind::kRectangular, 256, 128, Detrend::kConstant},
  };
  double worst = 0.0;
  for (const ScipyCase& c : cases) {
    const std::string out_file = (dir / "out.csv").string();
    std::ostringstream command;
    command << "/usr/bin/python3 " << script << " " << (dir / "in.csv").string() << " " << out_file
            << " " << fs << " " << c.segment << " " << c.overlap << " " << ToString(c.window) << " "
            << (c.detrend == Detrend::kNone ? "none" : "constant") << " 2>/dev/null";
    const int status = std::system(command.str().c_str());
    if (WIFEXITED(status) && WEXITSTATUS(status) == 77) GTEST_SKIP() << "scipy not importable";
    ASSERT_EQ(status, 0) << command.str();
    WelchOptions o;
    o.sample_rate_hz = fs;
    o.segment_samples = c.segment;
    o.overlap_samples = c.overlap;
    o.window = c.window;
    o.detrend = c.detrend;
    const CrossSpectra s = EstimateCrossSpectra(x, o);
    std::ifstream in(out_file);
    std::string line;
    int k = 0;
    const double scale_x = s.P(0, 0).real().maxCoeff(), scale_y = s.P(1, 1).real().maxCoeff();
    const double scale_xy = std::sqrt(scale_x * scale_y);
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      double v[6];
      char comma;
      fields >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4] >> comma >> v[5];
      ASSERT_LT(k, s.frequency_hz.size());
      EXPECT_NEAR(s.frequency_hz[k], v[0], 1e-12 * fs);
      const double ex = std::abs(s.P(0, 0)[k].real() - v[1]) / scale_x;
      const double ey = std::abs(s.P(1, 1)[k].real() - v[2]) / scale_y;
      const double exy = std::abs(s.P(0, 1)[k] - std::complex<double>(v[3], v[4])) / scale_xy;
      const double coherence =
          std::norm(s.P(0, 1)[k]) / (s.P(0, 0)[k].real() * s.P(1, 1)[k].real());
      // Coherence is 0/0 where detrending removed the whole bin (DC): compared elsewhere.
      const bool defined = s.P(0, 0)[k].real() > 1e-9 * scale_x && s.P(1, 1)[k].real() > 1e-9 * scale_y;
      const double ec = defined ? std::abs(coherence - v[5]) : 0.0;
      worst = std::max({worst, ex, ey, exy, ec});
      EXPECT_LT(std::max({ex, ey, exy, ec}), kScipyTolerance)
          << ToString(c.window) << " L=" << c.segment << " bin " << k << ": " << ex << " " << ey
          << " " << exy << " " << ec << " " << s.P(0, 0)[k].real() << " vs " << v[1];
      ++k;
    }
    EXPECT_EQ(k, s.frequency_hz.size()) << ToString(c.window);
  }
  std::cout << "largest deviation from scipy (relative to the peak density): " << worst << "\n";
  RecordProperty("scipy_largest_relative_deviation", std::to_string(worst));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace frlq::frf
