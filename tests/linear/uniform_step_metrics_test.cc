#include "linear/uniform_step_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/input_error.h"

namespace frlq {
namespace {

// The reference: the streaming accumulator fed sample by sample, as the design evaluator did.
UniformStepMetrics Reference(const Eigen::VectorXd& y, const Eigen::VectorXd& u, double T,
                             double target, const StepMetricsOptions& options, double from) {
  StepMetricsAccumulator accumulator(target, options);
  UniformStepMetrics out;
  for (Eigen::Index k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * T;
    accumulator.Add(t, y[k], u[k]);
    if (t > from) out.envelope = std::max(out.envelope, std::abs(y[k] - target));
  }
  out.metrics = accumulator.Finish();
  return out;
}

// Bit-for-bit equality (NaN equal to NaN), optionals included.
void ExpectSame(double a, double b, const char* what) {
  if (std::isnan(a) && std::isnan(b)) return;
  EXPECT_EQ(a, b) << what;
  EXPECT_EQ(std::signbit(a), std::signbit(b)) << what;
}
void ExpectSame(const std::optional<double>& a, const std::optional<double>& b,
                const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) ExpectSame(*a, *b, what);
}
// Interpolated times (settling, rise): the same formula, but the compiler may fuse its
// multiply-add (FMA) in one translation unit and not in another, so they agree to rounding:
// kInterpolationUlps units in the last place of the horizon.
constexpr double kInterpolationUlps = 4.0;
void ExpectClose(const std::optional<double>& a, const std::optional<double>& b, double horizon,
                 const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a && !(std::isnan(*a) && std::isnan(*b))) {
    EXPECT_NEAR(*a, *b, kInterpolationUlps * std::numeric_limits<double>::epsilon() * horizon)
        << what;
  }
}
void ExpectSame(const UniformStepMetrics& fast, const UniformStepMetrics& ref) {
  const StepMetrics &a = fast.metrics, &b = ref.metrics;
  ExpectSame(a.target, b.target, "target");
  ExpectSame(a.final_value, b.final_value, "final_value");
  ExpectSame(a.peak_value, b.peak_value, "peak_value");
  ExpectSame(a.peak_time_s, b.peak_time_s, "peak_time_s");
  ExpectSame(a.overshoot_fraction, b.overshoot_fraction, "overshoot");
  ExpectSame(a.undershoot_fraction, b.undershoot_fraction, "undershoot");
  ExpectSame(a.steady_state_error, b.steady_state_error, "steady_state_error");
  EXPECT_EQ(a.absolute_status, b.absolute_status);
  EXPECT_EQ(a.relative_status, b.relative_status);
  const double horizon = std::max(1.0, b.horizon_s);
  ExpectClose(a.settling_time_absolute_s, b.settling_time_absolute_s, horizon, "settling abs");
  ExpectClose(a.settling_time_relative_s, b.settling_time_relative_s, horizon, "settling rel");
  ExpectClose(a.rise_time_s, b.rise_time_s, horizon, "rise");
  ExpectSame(a.peak_input, b.peak_input, "peak_input");
  ExpectSame(a.horizon_s, b.horizon_s, "horizon");
  ExpectSame(fast.envelope, ref.envelope, "envelope");
}

// Property: on 200 seeded random step-like responses (second-order with random damping and
// frequency, noise, sign of the step, quantized values that make ties, responses that never
// settle or never rise), every field equals the accumulator's exactly, the interpolated times
// to rounding (ExpectClose).
TEST(UniformStepMetrics, EqualsTheAccumulatorOnRandomResponses) {
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int draw = 0; draw < 200; ++draw) {
    const Eigen::Index N = 2 + static_cast<Eigen::Index>(unit(rng) * 2000.0);
    const double T = std::pow(10.0, -4.0 + 2.0 * unit(rng));
    const double target = (unit(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -3.0 + 3.0 * unit(rng));
    const double zeta = 0.05 + 1.2 * unit(rng);
    const double wn = (0.5 + 20.0 * unit(rng)) / (static_cast<double>(N) * T);
    const double noise = unit(rng) < 0.3 ? 0.0 : 0.02 * unit(rng);
    const bool quantize = unit(rng) < 0.25;
    const double gain = unit(rng) < 0.1 ? 0.5 : 1.0;  // some never reach 90 %
    Eigen::VectorXd y(N), u(N);
    for (Eigen::Index k = 0; k < N; ++k) {
      const double t = static_cast<double>(k) * T;
      const double wd = wn * std::sqrt(std::max(1e-6, 1.0 - zeta * zeta));
      double value = gain * (1.0 - std::exp(-zeta * wn * t) * std::cos(wd * t)) +
                     noise * (unit(rng) - 0.5);
      if (quantize) value = std::round(value * 50.0) / 50.0;
      y[k] = target * value;
      u[k] = (unit(rng) - 0.5) * 10.0 * std::exp(-wn * t);
    }
    StepMetricsOptions options;
    options.absolute_band = std::abs(target) * (0.001 + 0.05 * unit(rng));
    const double from = unit(rng) < 0.1 ? -1.0 : unit(rng) * static_cast<double>(N) * T;
    SCOPED_TRACE("draw " + std::to_string(draw));
    ExpectSame(ComputeUniformStepMetrics(y, u, T, target, options, from),
               Reference(y, u, T, target, options, from));
  }
}

// Analytic cases: exactly on the band edge from the first sample (settled at t = 0), outside
// at the last sample (not settled), a flat response with ties (peak at the first of them).
TEST(UniformStepMetrics, EdgeCasesMatchTheAccumulator) {
  StepMetricsOptions options;
  options.absolute_band = 0.1;
  const double T = 0.01;
  Eigen::VectorXd y(5), u = Eigen::VectorXd::Zero(5);
  y << 0.95, 0.95, 1.05, 0.96, 1.0;  // every sample within the band
  UniformStepMetrics fast = ComputeUniformStepMetrics(y, u, T, 1.0, options, 0.0);
  ASSERT_TRUE(fast.metrics.settling_time_absolute_s.has_value());
  EXPECT_EQ(*fast.metrics.settling_time_absolute_s, 0.0);
  ExpectSame(fast, Reference(y, u, T, 1.0, options, 0.0));
  y << 0.0, 1.0, 1.0, 1.0, 0.5;  // outside at the end; ties at the peak
  fast = ComputeUniformStepMetrics(y, u, T, 1.0, options, 0.015);
  EXPECT_FALSE(fast.metrics.settling_time_absolute_s.has_value());
  EXPECT_EQ(fast.metrics.peak_time_s, 1.0 * T);
  EXPECT_EQ(fast.envelope, 0.5);  // samples at t = 0.02, 0.03, 0.04
  ExpectSame(fast, Reference(y, u, T, 1.0, options, 0.015));
}

// Non-finite samples go through the accumulator (order-dependent comparisons with NaN).
TEST(UniformStepMetrics, NonFiniteSamplesGiveTheAccumulatorResult) {
  StepMetricsOptions options;
  options.absolute_band = 0.05;
  Eigen::VectorXd y(6), u(6);
  y << 0.0, 0.5, std::numeric_limits<double>::quiet_NaN(), 1.2, 1.0, 1.0;
  u << 1.0, -3.0, 0.0, std::numeric_limits<double>::infinity(), 0.0, 0.0;
  ExpectSame(ComputeUniformStepMetrics(y, u, 0.1, 1.0, options, 0.05),
             Reference(y, u, 0.1, 1.0, options, 0.05));
}

TEST(UniformStepMetrics, RefusesBadSizes) {
  StepMetricsOptions options;
  options.absolute_band = 0.05;
  EXPECT_THROW(ComputeUniformStepMetrics(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), 0.1,
                                         1.0, options, 0.0),
               ContractError);
  EXPECT_THROW(ComputeUniformStepMetrics(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(2), 0.1,
                                         1.0, options, 0.0),
               ContractError);
}

}  // namespace
}  // namespace frlq
