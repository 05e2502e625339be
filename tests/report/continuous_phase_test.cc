#include "report/continuous_phase.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "core/input_error.h"

namespace frlq::report {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;
// The refined curve accumulates principal increments in double precision: the phase agrees with
// the analytic sum of factor phases to rounding (a few 1e-12 deg over ~1e4 increments).
constexpr double kPhaseToleranceDeg = 1e-7;

// A response as a product of factors whose continuous phase is known in closed form.
struct Factor {
  enum Kind { kIntegrator, kRealPole, kComplexPole, kComplexZero } kind;
  double omega = 1.0;  // rad/s
  double zeta = 0.0;
};

std::complex<double> Evaluate(const std::vector<Factor>& factors, double f_hz) {
  const std::complex<double> s(0.0, 2.0 * kPi * f_hz);
  std::complex<double> h = 1.0;
  for (const Factor& x : factors) {
    const double w = x.omega;
    switch (x.kind) {
      case Factor::kIntegrator: h /= s; break;
      case Factor::kRealPole: h /= (s / w + 1.0); break;
      case Factor::kComplexPole: h *= w * w / (s * s + 2.0 * x.zeta * w * s + w * w); break;
      case Factor::kComplexZero: h *= (s * s + 2.0 * x.zeta * w * s + w * w) / (w * w); break;
    }
  }
  return h;
}

// Continuous phase in degrees: each factor's phase is continuous in w > 0 on its own.
double AnalyticPhaseDeg(const std::vector<Factor>& factors, double f_hz) {
  const double v = 2.0 * kPi * f_hz;
  double phase = 0.0;
  for (const Factor& x : factors) {
    const double w = x.omega;
    switch (x.kind) {
      case Factor::kIntegrator: phase -= kPi / 2.0; break;
      case Factor::kRealPole: phase -= std::atan(v / w); break;
      case Factor::kComplexPole: phase -= std::atan2(2.0 * x.zeta * w * v, w * w - v * v); break;
      case Factor::kComplexZero: phase += std::atan2(2.0 * x.zeta * w * v, w * w - v * v); break;
    }
  }
  return phase * kDeg;
}

// Centre and half-power frequencies (Hz) of the complex pole pairs, as the report passes them.
std::vector<double> CriticalFrequencies(const std::vector<Factor>& factors) {
  std::vector<double> out;
  for (const Factor& x : factors) {
    if (x.kind != Factor::kComplexPole) continue;
    const double centre = x.omega * std::sqrt(1.0 - x.zeta * x.zeta), half = x.zeta * x.omega;
    for (double w : {centre - half, centre, centre + half}) out.push_back(w / (2.0 * kPi));
  }
  return out;
}

std::vector<double> LogGrid(double lo, double hi, int n) {
  std::vector<double> grid;
  for (int i = 0; i < n; ++i) grid.push_back(lo * std::pow(hi / lo, i / (n - 1.0)));
  return grid;
}

double LargestStep(const std::vector<double>& phase) {
  double largest = 0.0;
  for (std::size_t i = 1; i < phase.size(); ++i) {
    largest = std::max(largest, std::abs(phase[i] - phase[i - 1]));
  }
  return largest;
}

TEST(UnwrapPhaseDegTest, AddsMultiplesOf360AndKeepsGaps) {
  const std::vector<double> unwrapped = UnwrapPhaseDeg({170.0, -170.0, -150.0, NAN, 170.0, 10.0});
  EXPECT_DOUBLE_EQ(unwrapped[0], 170.0);
  EXPECT_DOUBLE_EQ(unwrapped[1], 190.0);
  EXPECT_DOUBLE_EQ(unwrapped[2], 210.0);
  EXPECT_TRUE(std::isnan(unwrapped[3]));
  EXPECT_DOUBLE_EQ(unwrapped[4], 170.0);  // unwrapped against 210: difference -40
  EXPECT_DOUBLE_EQ(unwrapped[5], 10.0);
}

// The report's failure case (issue 13): a lightly damped anti-resonance and two resonances
// between the points of the report's 600-point log grid (0.05-2000 Hz), the resonances in one
// grid interval (261.5-266.2 Hz). The wrapped samples, unwrapped, see a -360 deg turn as none
// (a 360 deg error from there on); the refined curve, given the poles' critical frequencies,
// follows the analytic phase, and without them it cannot see the double turn either.
TEST(ContinuousFrequencyResponseTest, FollowsLightlyDampedModesThatDefeatPlainUnwrapping) {
  const std::vector<Factor> plant = {{Factor::kIntegrator},
                                     {Factor::kRealPole, 2.0 * kPi * 3.0},
                                     {Factor::kComplexZero, 2.0 * kPi * 183.7, 2e-4},
                                     {Factor::kComplexPole, 2.0 * kPi * 262.5, 1e-4},
                                     {Factor::kComplexPole, 2.0 * kPi * 264.5, 1e-4}};
  const std::vector<double> grid = LogGrid(0.05, 2000.0, 600);
  const auto response = [&](double f) { return Evaluate(plant, f); };

  std::vector<double> wrapped;
  for (double f : grid) wrapped.push_back(std::arg(response(f)) * kDeg);
  const std::vector<double> naive = UnwrapPhaseDeg(wrapped);
  double naive_error = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    naive_error = std::max(naive_error, std::abs(naive[i] - AnalyticPhaseDeg(plant, grid[i])));
  }
  EXPECT_GT(naive_error, 300.0) << "the test case must defeat sample-by-sample unwrapping";

  EXPECT_GT(ContinuousFrequencyResponse(response, grid).phase_deg.back() -
                AnalyticPhaseDeg(plant, grid.back()),
            300.0)
      << "the critical frequencies must be needed";
  const FrequencyResponseCurve curve =
      ContinuousFrequencyResponse(response, grid, {}, CriticalFrequencies(plant));
  EXPECT_EQ(curve.unresolved_intervals, 0u);
  ASSERT_GT(curve.frequency.size(), grid.size());
  EXPECT_LE(LargestStep(curve.phase_deg), 20.0 + 1e-9);
  for (std::size_t i = 0; i < curve.frequency.size(); ++i) {
    ASSERT_NEAR(curve.phase_deg[i], AnalyticPhaseDeg(plant, curve.frequency[i]),
                kPhaseToleranceDeg)
        << "at " << curve.frequency[i] << " Hz";
    ASSERT_NEAR(curve.magnitude_db[i], 20.0 * std::log10(std::abs(response(curve.frequency[i]))),
                1e-12);
    if (i > 0) {
      ASSERT_GT(curve.frequency[i], curve.frequency[i - 1]);
    }
  }
  // Every grid point is kept.
  std::size_t found = 0;
  for (double f : curve.frequency) {
    if (std::find(grid.begin(), grid.end(), f) != grid.end()) ++found;
  }
  EXPECT_EQ(found, grid.size());
}

// Property over 20 seeded random responses: up to three lightly damped pole and zero pairs
// (damping 1e-5..0.3, log-uniform), an integrator, a real pole; a coarse 200-point grid.
TEST(ContinuousFrequencyResponseTest, RandomResponsesMatchTheAnalyticPhase) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> log_frequency(std::log(0.5), std::log(500.0));
  std::uniform_real_distribution<double> log_damping(std::log(1e-5), std::log(0.3));
  std::uniform_int_distribution<int> count(1, 3);
  for (int draw = 0; draw < 20; ++draw) {
    std::vector<Factor> factors = {{Factor::kIntegrator},
                                   {Factor::kRealPole, std::exp(log_frequency(rng))}};
    const int pairs = count(rng);
    for (int k = 0; k < pairs; ++k) {
      factors.push_back({Factor::kComplexPole, 2.0 * kPi * std::exp(log_frequency(rng)),
                         std::exp(log_damping(rng))});
      factors.push_back({Factor::kComplexZero, 2.0 * kPi * std::exp(log_frequency(rng)),
                         std::exp(log_damping(rng))});
    }
    const auto response = [&](double f) { return Evaluate(factors, f); };
    const FrequencyResponseCurve curve = ContinuousFrequencyResponse(
        response, LogGrid(0.1, 1000.0, 200), {}, CriticalFrequencies(factors));
    EXPECT_EQ(curve.unresolved_intervals, 0u) << "draw " << draw;
    EXPECT_LE(LargestStep(curve.phase_deg), 20.0 + 1e-9) << "draw " << draw;
    // The principal start value equals the analytic one up to a multiple of 360.
    const double offset =
        360.0 * std::round((curve.phase_deg[0] - AnalyticPhaseDeg(factors, curve.frequency[0])) /
                           360.0);
    for (std::size_t i = 0; i < curve.frequency.size(); ++i) {
      ASSERT_NEAR(curve.phase_deg[i] - offset, AnalyticPhaseDeg(factors, curve.frequency[i]),
                  kPhaseToleranceDeg)
          << "draw " << draw << " at " << curve.frequency[i] << " Hz";
    }
  }
}

TEST(ContinuousFrequencyResponseTest, CountsAPoleOnTheAxisAsUnresolvedAndLimitsPoints) {
  // 1/(1 - (f/10)^2): a pole exactly at 10 Hz on the axis, the phase jumps by 180 deg there.
  const auto response = [](double f) { return std::complex<double>(1.0 / (1.0 - f * f / 100.0)); };
  PhaseCurveOptions options;
  options.max_bisections = 12;
  const FrequencyResponseCurve curve =
      ContinuousFrequencyResponse(response, {1.0, 9.9, 10.1, 100.0}, options);
  EXPECT_EQ(curve.unresolved_intervals, 1u);
  EXPECT_LE(curve.frequency.size(), 4u + 12u);

  options.max_points = 5;
  const auto fast = [](double f) { return std::polar(1.0, 3.0 * f); };  // 172 deg per unit
  EXPECT_LE(ContinuousFrequencyResponse(fast, LogGrid(1.0, 100.0, 4), options).frequency.size(),
            5u);
}

TEST(ContinuousFrequencyResponseTest, GapsAtZerosAndRejectsBadInput) {
  const auto response = [](double f) { return std::complex<double>(f - 2.0); };
  const FrequencyResponseCurve curve = ContinuousFrequencyResponse(response, {1.0, 2.0, 3.0});
  EXPECT_TRUE(std::isnan(curve.phase_deg[1]));
  EXPECT_DOUBLE_EQ(curve.phase_deg[0], 180.0);
  EXPECT_DOUBLE_EQ(curve.phase_deg[2], 0.0);
  EXPECT_THROW(ContinuousFrequencyResponse(response, {1.0, 1.0}), ContractError);
  PhaseCurveOptions bad;
  bad.max_step_deg = 180.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("max_step_deg"), std::string::npos);
  EXPECT_THROW(ContinuousFrequencyResponse(response, {1.0, 2.0}, bad), ContractError);
}

}  // namespace
}  // namespace frlq::report
