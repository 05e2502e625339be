#include "linear/step_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <random>

#include "core/input_error.h"
#include "linear/simulation.h"

namespace frlq {
namespace {

Eigen::VectorXd Vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

// Hand-made sequences: every metric follows from a line or two of arithmetic.
constexpr double kArithmeticTol = 1e-14;

// The absolute band has no default (it is the spec's); these tests use 1/8 in = 3.175 mm, the
// band of a typical axis spec, and the default 2 % relative band.
constexpr double kEighthInchBand = 3.175e-3;
StepMetricsOptions EighthInchBand() {
  StepMetricsOptions options;
  options.absolute_band = kEighthInchBand;
  return options;
}
const Eigen::VectorXd kNoInput;

TEST(StepMetricsTest, InterpolatedCrossingsAndOvershootOnHandMadeSequence) {
  const Eigen::VectorXd t = Vec({0, 1, 2, 3, 4, 5});
  const Eigen::VectorXd y = Vec({0, 0.5, 1.2, 0.95, 1.01, 1.0});
  const Eigen::VectorXd u = Vec({3, -4, 1, 0, 0, 0});
  StepMetricsOptions options;
  options.absolute_band = 0.1;
  const StepMetrics m = ComputeStepMetrics(t, y, 1.0, u, options);
  EXPECT_EQ(m.target, 1.0);
  EXPECT_NEAR(m.overshoot_fraction, 0.2, kArithmeticTol);
  EXPECT_EQ(m.peak_value, 1.2);
  EXPECT_EQ(m.peak_time_s, 2.0);
  EXPECT_EQ(m.undershoot_fraction, 0.0);
  // Relative band 0.02: last outside at t = 3 (e = -0.05), inside at t = 4 (e = +0.01); the
  // line crosses e = -0.02 halfway.
  ASSERT_EQ(m.relative_status, SettlingStatus::kSettled);
  EXPECT_NEAR(*m.settling_time_relative_s, 3.5, kArithmeticTol);
  // Absolute band 0.1: last outside at t = 2 (e = +0.2), then e = -0.05: crosses e = +0.1 at
  // 2 + 0.1 / 0.25.
  ASSERT_EQ(m.absolute_status, SettlingStatus::kSettled);
  EXPECT_NEAR(*m.settling_time_absolute_s, 2.4, kArithmeticTol);
  // 10 % reached at 0.2 (0.1 / 0.5); 90 % at 1 + 0.4 / 0.7.
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, 1.0 + 0.4 / 0.7 - 0.2, kArithmeticTol);
  EXPECT_EQ(m.final_value, 1.0);
  EXPECT_EQ(m.steady_state_error, 0.0);
  EXPECT_EQ(m.peak_input, 4.0);
  EXPECT_EQ(m.horizon_s, 5.0);
}

// A sample exactly on the band edge counts as inside, so the settling time is that sample's time
// (no interpolation beyond it). 0.25 and 0.75 are exact in binary.
TEST(StepMetricsTest, SettledExactlyAtASample) {
  const Eigen::VectorXd t = Vec({0, 0.5, 1.0, 1.5, 2.0});
  const Eigen::VectorXd y = Vec({0, 0.5, 0.75, 1.0, 1.0});
  StepMetricsOptions options;
  options.absolute_band = 0.25;
  const StepMetrics m = ComputeStepMetrics(t, y, 1.0, Eigen::VectorXd(), options);
  ASSERT_EQ(m.absolute_status, SettlingStatus::kSettled);
  EXPECT_EQ(*m.settling_time_absolute_s, 1.0);
  EXPECT_EQ(m.peak_input, 0.0);  // no input given
  // A response inside the band from the first sample settles at t[0].
  const StepMetrics inside =
      ComputeStepMetrics(t, Vec({1, 1, 1, 1, 1}), 1.0, Eigen::VectorXd(), options);
  EXPECT_EQ(*inside.settling_time_absolute_s, 0.0);
}

TEST(StepMetricsTest, NeverSettlesIsAnExplicitStatus) {
  const Eigen::VectorXd t = Vec({0, 1, 2, 3});
  // Converges to 0.9 instead of 1: the error 0.1 exceeds both the 3.175 mm absolute band and
  // the 2 % relative band at the last sample.
  const StepMetrics m = ComputeStepMetrics(t, Vec({0, 0.6, 0.85, 0.9}), 1.0, kNoInput, EighthInchBand());
  EXPECT_EQ(m.absolute_status, SettlingStatus::kNotSettledWithinHorizon);
  EXPECT_FALSE(m.settling_time_absolute_s.has_value());
  EXPECT_EQ(m.relative_status, SettlingStatus::kNotSettledWithinHorizon);
  EXPECT_FALSE(m.settling_time_relative_s.has_value());
  EXPECT_NEAR(m.steady_state_error, 0.1, kArithmeticTol);
  // 90 % reached exactly at the last sample.
  ASSERT_TRUE(m.rise_time_s.has_value());
  // Never reaching 90 %: no rise time.
  const StepMetrics slow = ComputeStepMetrics(t, Vec({0, 0.3, 0.5, 0.6}), 1.0, kNoInput, EighthInchBand());
  EXPECT_FALSE(slow.rise_time_s.has_value());
  EXPECT_STREQ(ToString(SettlingStatus::kNotSettledWithinHorizon), "not_settled_within_horizon");
  EXPECT_STREQ(ToString(SettlingStatus::kSettled), "settled");
}

// A negative step is the mirror image of a positive one: same fractions and times, signed
// values. The initial dip is against the step direction (undershoot).
TEST(StepMetricsTest, NegativeStepMirrorsPositiveStep) {
  const Eigen::VectorXd t = Vec({0, 1, 2, 3, 4, 5, 6});
  const Eigen::VectorXd y = Vec({0, -0.1, 0.6, 1.1, 0.97, 1.005, 1.0});
  const StepMetrics up = ComputeStepMetrics(t, 2.0 * y, 2.0, kNoInput, EighthInchBand());
  const StepMetrics down = ComputeStepMetrics(t, -2.0 * y, -2.0, kNoInput, EighthInchBand());
  EXPECT_NEAR(up.overshoot_fraction, 0.1, kArithmeticTol);
  EXPECT_EQ(down.overshoot_fraction, up.overshoot_fraction);
  EXPECT_NEAR(up.undershoot_fraction, 0.1, kArithmeticTol);
  EXPECT_EQ(down.undershoot_fraction, up.undershoot_fraction);
  EXPECT_EQ(down.peak_value, -up.peak_value);
  EXPECT_EQ(down.peak_time_s, 3.0);
  EXPECT_EQ(down.settling_time_relative_s, up.settling_time_relative_s);
  EXPECT_EQ(down.settling_time_absolute_s, up.settling_time_absolute_s);
  EXPECT_EQ(down.rise_time_s, up.rise_time_s);
  EXPECT_EQ(down.target, -2.0);
  EXPECT_EQ(down.final_value, -2.0);
}

// Underdamped second order wn^2/(s^2 + 2 zeta wn s + wn^2), simulated exactly (ZOH of a step) at
// T = 1e-4 s. Closed form: y(t) = 1 - e^{-zeta wn t}(cos wd t + zeta/sqrt(1-zeta^2) sin wd t),
// peak at pi/wd with overshoot exp(-zeta pi/sqrt(1-zeta^2)). Rise and settling times are the
// roots of y(t) = level of the closed form, found by bisection.
TEST(StepMetricsTest, LightlyDampedSecondOrderMatchesClosedForm) {
  const double wn = 20.0, zeta = 0.15, T = 1e-4, t_final = 3.0;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const StateSpace s = MakeStateSpace(
      (Eigen::MatrixXd(2, 2) << 0, 1, -wn * wn, -2 * zeta * wn).finished(),
      (Eigen::MatrixXd(2, 1) << 0, wn * wn).finished(), (Eigen::MatrixXd(1, 2) << 1, 0).finished());
  const SimulationResult r = SimulateStep(s, 1.0, t_final, T);
  const StepMetrics m =
      ComputeStepMetrics(r.time_s, r.outputs.row(0).transpose(), 1.0, r.inputs.row(0).transpose(),
                         EighthInchBand());
  auto y = [&](double t) {
    return 1.0 - std::exp(-zeta * wn * t) *
                     (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
  };
  auto bisect = [](const std::function<double(double)>& f, double lo, double hi) {
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((f(lo) < 0) == (f(mid) < 0) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // Sampled peak: within (T/2)^2 |y''| / 2 ~ 1e-8 of the true peak.
  constexpr double kPeakTol = 1e-7;
  EXPECT_NEAR(m.overshoot_fraction, std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta)),
              kPeakTol);
  EXPECT_NEAR(m.peak_time_s, std::numbers::pi / wd, T);
  // Linear interpolation between samples: time error <= (T^2/8) |y''| / |y'| ~ 1e-7 s here.
  constexpr double kInterpolatedTimeTol = 1e-6;
  const double t10 = bisect([&](double t) { return y(t) - 0.1; }, 0.0, 0.5 * std::numbers::pi / wd);
  const double t90 = bisect([&](double t) { return y(t) - 0.9; }, 0.0, std::numbers::pi / wd);
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, t90 - t10, kInterpolatedTimeTol);
  // Settling into the 2 % band: scan the closed form backwards on a fine grid for the last
  // crossing of |y - 1| = 0.02, then bisect.
  auto last_exit = [&](double band) {
    const double dt = 1e-5;
    for (double t = t_final; t > 0.0; t -= dt) {
      if (std::abs(y(t - dt) - 1.0) > band) {
        return bisect([&](double x) { return std::abs(y(x) - 1.0) - band; }, t - dt, t);
      }
    }
    return 0.0;
  };
  ASSERT_EQ(m.relative_status, SettlingStatus::kSettled);
  EXPECT_NEAR(*m.settling_time_relative_s, last_exit(0.02), kInterpolatedTimeTol);
  ASSERT_EQ(m.absolute_status, SettlingStatus::kSettled);
  EXPECT_NEAR(*m.settling_time_absolute_s, last_exit(kEighthInchBand), kInterpolatedTimeTol);
  // The envelope estimate 4/(zeta wn) = 1.33 s is only an approximation of the 2 % time.
  EXPECT_NEAR(*m.settling_time_relative_s, 4.0 / (zeta * wn), 0.2);
  EXPECT_EQ(m.peak_input, 1.0);
  EXPECT_NEAR(m.steady_state_error, std::abs(y(t_final) - 1.0), 1e-12);
  // A horizon that ends inside an excursion from the 0.1 mm band reports "not settled".
  StepMetricsOptions tight;
  tight.absolute_band = 1e-4;
  const StepMetrics short_horizon = ComputeStepMetrics(
      r.time_s.head(5001), r.outputs.row(0).head(5001).transpose(), 1.0, Eigen::VectorXd(), tight);
  EXPECT_EQ(short_horizon.absolute_status, SettlingStatus::kNotSettledWithinHorizon);
}

// First-order lag 1/(tau s + 1) stepped to x_ref = 0.5588 m (the IIBM travel): y = x_ref (1 -
// e^{-t/tau}), so the 10-90 % rise time is tau ln 9, the 2 % settling time tau ln 50 and the
// absolute-band settling time tau ln(x_ref / band). No overshoot, no undershoot.
TEST(StepMetricsTest, FirstOrderLagClosedFormTimes) {
  const double tau = 0.08, x_ref = 0.5588, T = 1e-4;
  const StateSpace lag = MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau),
                                        Eigen::MatrixXd::Constant(1, 1, 1.0 / tau),
                                        Eigen::MatrixXd::Constant(1, 1, 1.0));
  const SimulationResult r = SimulateStep(lag, x_ref, 1.0, T);
  const StepMetrics m = ComputeStepMetrics(r.time_s, r.outputs.row(0).transpose(), x_ref,
                                           r.inputs.row(0).transpose(), EighthInchBand());
  // Interpolation error of an exponential over T = 1e-4 s: (T^2/8) / tau ~ 2e-8 s.
  constexpr double kInterpolatedTimeTol = 1e-7;
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(9.0), kInterpolatedTimeTol);
  ASSERT_EQ(m.relative_status, SettlingStatus::kSettled);
  EXPECT_NEAR(*m.settling_time_relative_s, tau * std::log(50.0), kInterpolatedTimeTol);
  ASSERT_EQ(m.absolute_status, SettlingStatus::kSettled);
  EXPECT_NEAR(*m.settling_time_absolute_s, tau * std::log(x_ref / 3.175e-3), kInterpolatedTimeTol);
  EXPECT_EQ(m.overshoot_fraction, 0.0);
  EXPECT_EQ(m.undershoot_fraction, 0.0);
  EXPECT_NEAR(m.steady_state_error, x_ref * std::exp(-1.0 / tau), 1e-12);
  EXPECT_EQ(m.peak_input, x_ref);
  EXPECT_NEAR(m.horizon_s, 1.0, 1e-12);
}

TEST(StepMetricsTest, OptionsValidationAndContract) {
  StepMetricsOptions options;
  std::string error;
  // The default absolute band is unset (NaN): refused, naming the field.
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("absolute_band = nan"), std::string::npos) << error;
  EXPECT_THROW(ComputeStepMetrics(Vec({0, 1}), Vec({0, 1}), 1.0, kNoInput, StepMetricsOptions{}),
               ContractError);
  options = EighthInchBand();
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.absolute_band = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("absolute_band = 0"), std::string::npos) << error;
  options = EighthInchBand();
  options.relative_band = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("relative_band = 1.5"), std::string::npos) << error;
  options = EighthInchBand();
  options.rise_low = 0.9;
  options.rise_high = 0.1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("rise_low = 0.9"), std::string::npos) << error;
  EXPECT_THROW(ComputeStepMetrics(Vec({0, 1}), Vec({0, 1}), 1.0, Eigen::VectorXd(), options),
               ContractError);
  EXPECT_THROW(ComputeStepMetrics(Vec({0, 1}), Vec({0, 1}), 0.0, kNoInput, EighthInchBand()),
               ContractError);
  EXPECT_THROW(ComputeStepMetrics(Vec({0, 1, 2}), Vec({0, 1}), 1.0, kNoInput, EighthInchBand()),
               ContractError);
  EXPECT_THROW(ComputeStepMetrics(Vec({0, 1, 1}), Vec({0, 1, 1}), 1.0, kNoInput, EighthInchBand()),
               ContractError);
  EXPECT_THROW(ComputeStepMetrics(Vec({0}), Vec({0}), 1.0, kNoInput, EighthInchBand()), ContractError);
  EXPECT_THROW(ComputeStepMetrics(Vec({0, 1}), Vec({0, 1}), 1.0, Vec({1, 2, 3}), EighthInchBand()),
               ContractError);
}

TEST(SteadyStateAmplitudeTest, HalfPeakToPeakAfterStartTime) {
  const Eigen::Index N = 1001;
  Eigen::VectorXd t(N), x(N);
  for (Eigen::Index k = 0; k < N; ++k) {
    t(k) = 0.01 * k;
    // A large transient before t = 5, then 0.3 sin + 0.1 offset sampled at its crests.
    x(k) = (t(k) < 5.0 ? 10.0 : 0.0) + 0.1 + 0.3 * std::sin(std::numbers::pi / 2 * k);
  }
  EXPECT_NEAR(SteadyStateAmplitude(t, x, 5.0), 0.3, 1e-12);
  EXPECT_NEAR(SteadyStateAmplitude(t, x, 0.0), (10.4 - (-0.2)) / 2.0, 1e-12);
  EXPECT_THROW(SteadyStateAmplitude(t, x, 20.0), ContractError);
  EXPECT_THROW(SteadyStateAmplitude(t.head(3), x, 0.0), ContractError);
}

// Property: the streaming accumulator (which ComputeStepMetrics is built on) agrees bit for bit
// with a direct, array-based transcription of the documented conventions (the implementation
// before the accumulator existed), on 20 random responses with random targets of either sign,
// random bands and non-uniform times, including responses that end outside the band.
struct ReferenceMetrics {
  std::optional<double> settling_abs, settling_rel, rise;
  double peak = 0.0, peak_time = 0.0, overshoot = 0.0, undershoot = 0.0, sse = 0.0, peak_u = 0.0;
};
std::optional<double> ReferenceSettling(const Eigen::VectorXd& t, const Eigen::VectorXd& z,
                                        double r, double band) {
  const Eigen::Index N = z.size();
  if (std::abs(z(N - 1) - r) > band) return std::nullopt;
  Eigen::Index k = -1;
  for (Eigen::Index j = N - 1; j >= 0; --j) {
    if (std::abs(z(j) - r) > band) {
      k = j;
      break;
    }
  }
  if (k < 0) return t(0);
  const double e0 = z(k) - r, e1 = z(k + 1) - r;
  const double edge = e0 > 0.0 ? band : -band;
  return t(k) + (e0 - edge) / (e0 - e1) * (t(k + 1) - t(k));
}
std::optional<double> ReferenceCrossing(const Eigen::VectorXd& t, const Eigen::VectorXd& z,
                                        double level) {
  for (Eigen::Index k = 0; k < z.size(); ++k) {
    if (z(k) >= level) {
      if (k == 0) return t(0);
      return t(k - 1) + (level - z(k - 1)) / (z(k) - z(k - 1)) * (t(k) - t(k - 1));
    }
  }
  return std::nullopt;
}

TEST(StepMetricsAccumulatorTest, AgreesExactlyWithArrayReferenceOnRandomResponses) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int draw = 0; draw < 20; ++draw) {
    const Eigen::Index N = 2 + static_cast<Eigen::Index>(uniform(rng) * 400);
    const double target = (uniform(rng) < 0.5 ? -1.0 : 1.0) * (0.1 + uniform(rng));
    const double zeta = 0.05 + 0.9 * uniform(rng), wn = 5.0 + 40.0 * uniform(rng);
    Eigen::VectorXd t(N), y(N), u(N);
    double time = 0.0;
    for (Eigen::Index k = 0; k < N; ++k) {
      t(k) = time;
      time += 1e-3 * (0.5 + uniform(rng));
      const double wd = wn * std::sqrt(1.0 - zeta * zeta);
      const double settle = 1.0 - std::exp(-zeta * wn * t(k)) * std::cos(wd * t(k));
      // Some draws stop early (not settled), some get noise that re-enters the band.
      y(k) = target * (settle + 0.01 * (uniform(rng) - 0.5));
      u(k) = 10.0 * (uniform(rng) - 0.5);
    }
    StepMetricsOptions options;
    options.absolute_band = 0.002 + 0.05 * uniform(rng);
    options.relative_band = 0.01 + 0.1 * uniform(rng);
    const StepMetrics m = ComputeStepMetrics(t, y, target, u, options);

    const double sign = target > 0.0 ? 1.0 : -1.0, r = std::abs(target);
    const Eigen::VectorXd z = sign * y;
    Eigen::Index peak_index = 0;
    const double peak = z.maxCoeff(&peak_index);
    EXPECT_EQ(m.peak_value, sign * peak) << draw;
    EXPECT_EQ(m.peak_time_s, t(peak_index)) << draw;
    EXPECT_EQ(m.overshoot_fraction, std::max(0.0, (peak - r) / r)) << draw;
    EXPECT_EQ(m.undershoot_fraction, std::max(0.0, -z.minCoeff()) / r) << draw;
    EXPECT_EQ(m.steady_state_error, std::abs(y(N - 1) - target)) << draw;
    EXPECT_EQ(m.peak_input, u.cwiseAbs().maxCoeff()) << draw;
    EXPECT_EQ(m.settling_time_absolute_s, ReferenceSettling(t, z, r, options.absolute_band))
        << draw;
    EXPECT_EQ(m.settling_time_relative_s, ReferenceSettling(t, z, r, options.relative_band * r))
        << draw;
    const auto lo = ReferenceCrossing(t, z, options.rise_low * r);
    const auto hi = ReferenceCrossing(t, z, options.rise_high * r);
    EXPECT_EQ(m.rise_time_s.has_value(), lo.has_value() && hi.has_value()) << draw;
    if (lo && hi) EXPECT_EQ(*m.rise_time_s, *hi - *lo) << draw;

    StepMetricsAccumulator accumulator(target, options);
    for (Eigen::Index k = 0; k < N; ++k) accumulator.Add(t(k), y(k), u(k));
    const StepMetrics streamed = accumulator.Finish();
    EXPECT_EQ(streamed.settling_time_absolute_s, m.settling_time_absolute_s) << draw;
    EXPECT_EQ(streamed.peak_value, m.peak_value) << draw;
  }
}

TEST(StepMetricsAccumulatorTest, FinishNeedsTwoSamples) {
  StepMetricsAccumulator accumulator(1.0, EighthInchBand());
  accumulator.Add(0.0, 0.5, 0.0);
  EXPECT_THROW(accumulator.Finish(), ContractError);
}

}  // namespace
}  // namespace frlq
