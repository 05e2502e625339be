// FRF estimators against analytic discrete systems (exact and leakage-bounded cases), coverage of
// the stated confidence discs over many seeds (a property with a binomial tolerance), and the
// closed-loop case where the direct H1 is biased towards its theoretical limit while the indirect
// estimate is not.
#include "frf/frf_estimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>
#include <random>

namespace frlq::frf {
namespace {

using Complex = std::complex<double>;
const double kPi = std::acos(-1.0);

// y[k] = sum_i a_i y[k-i] + sum_i b_i u[k-i] (i >= 1): H(z) = B(z^-1) / (1 - A(z^-1)).
struct Difference {
  std::vector<double> a, b;
  Complex Response(double f_hz, double fs) const {
    const Complex z1 = std::polar(1.0, -2.0 * kPi * f_hz / fs);
    Complex num = 0.0, den = 1.0, zi = 1.0;
    for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
      zi *= z1;
      if (i < b.size()) num += b[i] * zi;
      if (i < a.size()) den -= a[i] * zi;
    }
    return num / den;
  }
  Eigen::VectorXd Filter(const Eigen::VectorXd& u) const {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(u.size());
    for (Eigen::Index k = 0; k < u.size(); ++k) {
      for (std::size_t i = 1; i <= a.size() && static_cast<Eigen::Index>(i) <= k; ++i) y[k] += a[i - 1] * y[k - i];
      for (std::size_t i = 1; i <= b.size() && static_cast<Eigen::Index>(i) <= k; ++i) y[k] += b[i - 1] * u[k - i];
    }
    return y;
  }
};

const Difference kFirstOrder{{0.9}, {0.1}};  // unit DC gain, time constant ~10 samples
// A lightly damped resonance at fs/20 (pole radius 0.97) with a zero.
Difference SecondOrder() {
  const double r = 0.97, w = 2.0 * kPi / 20.0;
  return {{2.0 * r * std::cos(w), -r * r}, {0.02, 0.01}};
}

// A multisine on bins 1..N/4 with random phases, `periods` periods.
Eigen::VectorXd Multisine(int N, int periods, std::mt19937_64& rng, std::vector<int>* bins) {
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  Eigen::VectorXd one = Eigen::VectorXd::Zero(N);
  bins->clear();
  for (int k = 1; k <= N / 4; k += 3) {
    bins->push_back(k);
    const double ph = phase(rng);
    for (int t = 0; t < N; ++t) one[t] += std::cos(2.0 * kPi * k * t / N + ph);
  }
  one /= one.cwiseAbs().maxCoeff();
  Eigen::VectorXd x(static_cast<Eigen::Index>(N) * periods);
  for (int p = 0; p < periods; ++p) x.segment(static_cast<Eigen::Index>(p) * N, N) = one;
  return x;
}

Eigen::VectorXd Noise(Eigen::Index n, double sd, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, sd);
  Eigen::VectorXd e(n);
  for (Eigen::Index t = 0; t < n; ++t) e[t] = normal(rng);
  return e;
}

TEST(FrfEstimateTest, FisherQuantileMatchesKnownValues) {
  // F_{2,m} upper quantiles from tables (Abramowitz & Stegun 26.6): F_{2,10;0.05} = 4.1028,
  // F_{2,20;0.05} = 3.4928; m -> infinity: -ln(alpha) (chi^2_2 / 2).
  EXPECT_NEAR(FisherTwoQuantile(10, 0.05), 4.1028, 1e-4);
  EXPECT_NEAR(FisherTwoQuantile(20, 0.05), 3.4928, 1e-4);
  EXPECT_NEAR(FisherTwoQuantile(1e9, 0.05), -std::log(0.05), 1e-6);
}

TEST(FrfEstimateTest, PeriodicEstimateIsExactWithoutNoise) {
  const double fs = 1000.0;
  const int N = 1024;
  std::mt19937_64 rng(1);
  for (const Difference& system : {kFirstOrder, SecondOrder()}) {
    std::vector<int> bins;
    const Eigen::VectorXd u = Multisine(N, 6, rng, &bins);
    PeriodicOptions o;
    o.sample_rate_hz = fs;
    o.period_samples = N;
    o.transient_periods = 2;  // 0.97^2048 ~ 1e-27: the transient is gone
    const FrfEstimate e = EstimateFrfPeriodic({{u, system.Filter(u), {}}}, o);
    ASSERT_EQ(e.size(), static_cast<Eigen::Index>(bins.size()));
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const Complex h = system.Response(e.frequency_hz[i], fs);
      EXPECT_LT(std::abs(e.response[i] - h), 1e-10 * std::abs(h)) << e.frequency_hz[i];
    }
    // Linear and noise-free: nothing at the non-excited bins (ratio 0/0 guarded: NaN or ~0).
    EXPECT_FALSE(e.nonexcited_power_to_noise > 10.0);
  }
}

TEST(FrfEstimateTest, WelchH1AndH2OnNoiseFreeDataMatchTheAnalyticResponse) {
  const double fs = 1000.0;
  std::mt19937_64 rng(2);
  const Eigen::VectorXd u = Noise(1 << 18, 1.0, rng);
  for (const Difference& system : {kFirstOrder, SecondOrder()}) {
    const Eigen::VectorXd y = system.Filter(u);
    FrfOptions o;
    o.welch.sample_rate_hz = fs;
    o.welch.segment_samples = 4096;
    for (FrfEstimator est : {FrfEstimator::kH1, FrfEstimator::kH2}) {
      const FrfEstimate e = EstimateFrf(u, y, est, o);
      double worst = 0.0;
      for (Eigen::Index i = 0; i < e.size(); ++i) {
        const Complex h = system.Response(e.frequency_hz[i], fs);
        worst = std::max(worst, std::abs(e.response[i] - h) / std::abs(h));
        EXPECT_GT(e.coherence[i], 0.99);
      }
      // Hann leakage bias with a segment 100x the slowest time constant (~35 samples): < 1 %.
      EXPECT_LT(worst, 1e-2) << ToString(est);
    }
  }
}

// Fraction of points whose disc contains the true response, over `seeds` experiments.
template <typename Experiment>
double Coverage(int seeds, Experiment experiment) {
  long inside = 0, total = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    const auto [estimate, truth] = experiment(seed);
    for (Eigen::Index i = 0; i < estimate.size(); ++i) {
      inside += std::abs(estimate.response[i] - truth[i]) <= estimate.ci_radius[i];
      ++total;
    }
  }
  return static_cast<double>(inside) / total;
}

TEST(FrfEstimateTest, PeriodicDiscsCoverAtTheStatedLevelOverSeeds) {
  const double fs = 1000.0;
  const int N = 512, periods = 6;
  for (const double level : {0.95, 0.80}) {
    for (const Difference& system : {kFirstOrder, SecondOrder()}) {
      const double coverage = Coverage(200, [&](int seed) {
        std::mt19937_64 rng(1000 + seed);
        std::vector<int> bins;
        const Eigen::VectorXd u = Multisine(N, periods + 1, rng, &bins);
        const Eigen::VectorXd y = system.Filter(u) + Noise(u.size(), 0.05, rng);
        PeriodicOptions o;
        o.sample_rate_hz = fs;
        o.period_samples = N;
        o.transient_periods = 1;
        o.confidence_level = level;
        o.excited_bins = bins;
        FrfEstimate e = EstimateFrfPeriodic({{u, y, {}}}, o);
        Eigen::VectorXcd truth(e.size());
        for (Eigen::Index i = 0; i < e.size(); ++i) truth[i] = system.Response(e.frequency_hz[i], fs);
        return std::make_pair(std::move(e), truth);
      });
      // 200 seeds x 43 lines = 8600 independent trials: binomial sd <= 0.0043; 4 sd.
      std::cout << "periodic coverage at " << level << ": " << coverage << "\n";
      EXPECT_NEAR(coverage, level, 0.018);
    }
  }
}

TEST(FrfEstimateTest, WelchH1DiscsCoverAtTheStatedLevelOverSeeds) {
  const double fs = 1000.0;
  struct Case {
    WindowKind window;
    int overlap;
  };
  for (const Case c : {Case{WindowKind::kHann, 512}, Case{WindowKind::kHann, 0},
                       Case{WindowKind::kRectangular, 0}}) {
    const double coverage = Coverage(100, [&](int seed) {
      std::mt19937_64 rng(5000 + seed);
      const Eigen::VectorXd u = Noise(1024 * 40, 1.0, rng);
      const Eigen::VectorXd y = kFirstOrder.Filter(u) + Noise(u.size(), 0.3, rng);
      FrfOptions o;
      o.welch.sample_rate_hz = fs;
      o.welch.segment_samples = 1024;
      o.welch.overlap_samples = c.overlap;
      o.welch.window = c.window;
      FrfEstimate e = EstimateFrf(u, y, FrfEstimator::kH1, o);
      Eigen::VectorXcd truth(e.size());
      for (Eigen::Index i = 0; i < e.size(); ++i) truth[i] = kFirstOrder.Response(e.frequency_hz[i], fs);
      return std::make_pair(std::move(e), truth);
    });
    std::cout << "Welch H1 coverage at 0.95, " << ToString(c.window) << " overlap " << c.overlap
              << ": " << coverage << "\n";
    // Bins of one record are nearly independent but not exactly (window, leakage of the
    // rectangular window), and n_eff approximates overlapped averages: 2 points.
    EXPECT_NEAR(coverage, 0.95, 0.02) << ToString(c.window) << " overlap " << c.overlap;
  }
}

// Closed loop u = r - k (y + n): measurement noise n enters u. The direct H1 tends to
// (G Phi_r - conj(C) Phi_n) / (Phi_r + |C|^2 Phi_n) (C = k, white r and n); the indirect to G.
TEST(FrfEstimateTest, ClosedLoopIndirectIsUnbiasedAndDirectIsBiasedAsTheoryPredicts) {
  const double fs = 1000.0, k_c = 2.0, sd_r = 1.0, sd_n = 0.5;
  const Difference plant{{0.95}, {0.1}};
  const int seeds = 20;
  FrfOptions o;
  o.welch.sample_rate_hz = fs;
  o.welch.segment_samples = 512;
  o.band_max_hz = 100.0;
  std::vector<FrfEstimate> direct, indirect;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 rng(77 + seed);
    const Eigen::Index n = 512 * 64;
    const Eigen::VectorXd r = Noise(n, sd_r, rng), noise = Noise(n, sd_n, rng);
    Eigen::VectorXd u(n), y(n), y_measured(n);
    double y_prev = 0.0, u_prev = 0.0;
    for (Eigen::Index t = 0; t < n; ++t) {
      y[t] = 0.95 * y_prev + 0.1 * u_prev;  // plant: y[t] from u[t-1]
      y_measured[t] = y[t] + noise[t];
      u[t] = r[t] - k_c * y_measured[t];
      y_prev = y[t];
      u_prev = u[t];
    }
    direct.push_back(EstimateFrf(u, y_measured, FrfEstimator::kH1, o));
    indirect.push_back(EstimateFrfIndirect(r, u, y_measured, o));
  }
  const Eigen::Index points = direct[0].size();
  int indirect_outside = 0, direct_biased = 0, direct_off_theory = 0;
  double worst_indirect_z = 0.0, median_direct_z = 0.0;
  std::vector<double> direct_z;
  for (Eigen::Index i = 0; i < points; ++i) {
    const double f = direct[0].frequency_hz[i];
    const Complex g = plant.Response(f, fs);
    const double pr = sd_r * sd_r, pn = sd_n * sd_n;
    const Complex limit = (g * pr - k_c * pn) / (pr + k_c * k_c * pn);
    Complex mean_d = 0.0, mean_i = 0.0;
    double var_d = 0.0, var_i = 0.0;
    for (int s = 0; s < seeds; ++s) {
      mean_d += direct[s].response[i] / double(seeds);
      mean_i += indirect[s].response[i] / double(seeds);
      var_d += std::pow(direct[s].sd[i], 2) / (double(seeds) * seeds);
      var_i += std::pow(indirect[s].sd[i], 2) / (double(seeds) * seeds);
    }
    // z = distance of the mean from a value in units of the mean's sd (complex: ~Rayleigh, so
    // P(z > 3) = exp(-9) ~ 1e-4 per point).
    const double z_i = std::abs(mean_i - g) / std::sqrt(var_i);
    const double z_d = std::abs(mean_d - g) / std::sqrt(var_d);
    const double z_d_limit = std::abs(mean_d - limit) / std::sqrt(var_d);
    worst_indirect_z = std::max(worst_indirect_z, z_i);
    direct_z.push_back(z_d);
    indirect_outside += z_i > 3.0;
    direct_biased += z_d > 10.0;
    direct_off_theory += z_d_limit > 3.0;
  }
  std::sort(direct_z.begin(), direct_z.end());
  median_direct_z = direct_z[direct_z.size() / 2];
  std::cout << "closed loop, " << points << " points: indirect worst |bias|/sd " << worst_indirect_z
            << "; direct median |bias|/sd " << median_direct_z << ", " << direct_biased
            << " points beyond 10 sd; " << direct_off_theory
            << " points off the theoretical biased limit by > 3 sd\n";
  EXPECT_LE(indirect_outside, 1 + points / 100);
  EXPECT_GE(direct_biased, points * 9 / 10);
  EXPECT_LE(direct_off_theory, 1 + points / 100);
}

TEST(FrfEstimateTest, RobustMethodSeparatesNonlinearDistortionFromNoise) {
  // y = v + c v^3, v = G u, c v^3 = 30 % of v at its peak: an odd nonlinearity far above the noise; M = 8 random-phase records of 4 periods.
  const double fs = 1000.0;
  const int N = 512;
  std::vector<PeriodicRecord> linear, nonlinear;
  std::vector<int> bins;
  for (int m = 0; m < 8; ++m) {
    std::mt19937_64 rng(300 + m);
    const Eigen::VectorXd u = Multisine(N, 5, rng, &bins);
    const Eigen::VectorXd v = kFirstOrder.Filter(u);
    const Eigen::VectorXd noise = Noise(u.size(), 0.001, rng);
    linear.push_back({u, v + noise, {}});
    const double c = 0.3 / std::pow(v.cwiseAbs().maxCoeff(), 2);  // cubic = 30 % of v at its peak
    nonlinear.push_back({u, v + c * v.array().cube().matrix() + noise, {}});
  }
  PeriodicOptions o;
  o.sample_rate_hz = fs;
  o.period_samples = N;
  o.excited_bins = bins;
  const FrfEstimate lin = EstimateFrfPeriodic(linear, o);
  const FrfEstimate nl = EstimateFrfPeriodic(nonlinear, o);
  const double lin_ratio = lin.nonlinear_sd.mean() / lin.noise_sd.mean();
  const double nl_ratio = nl.nonlinear_sd.mean() / nl.noise_sd.mean();
  std::cout << "nonlinear/noise sd: linear " << lin_ratio << ", cubic " << nl_ratio
            << "; non-excited power/noise: linear " << lin.nonexcited_power_to_noise << ", cubic "
            << nl.nonexcited_power_to_noise << "\n";
  EXPECT_LT(lin_ratio, 1.5);
  EXPECT_GT(nl_ratio, 5.0);
  EXPECT_LT(lin.nonexcited_power_to_noise, 2.0);
  EXPECT_GT(nl.nonexcited_power_to_noise, 100.0);
}

}  // namespace
}  // namespace frlq::frf
