// Tests of the problem spec's loop signals, disturbance tests and margin minima
// (model/spec.h): the problem facts the library reads instead of defaults of its own.
#include "model/spec.h"

#include <gtest/gtest.h>

#include "core/input_error.h"

namespace frlq {
namespace {

const std::string kBase =
    "travel_m: 0.5\nsettling_time_s: 0.5\nsettling_band_m: 3e-3\novershoot_fraction_max: 0.05\n"
    "steady_state_error_max_m: 3e-3\ncounts_per_metre: 40000\n";

TEST(SpecDisturbancesTest, DeclaredTestsLoadWithTheirUnits) {
  const Spec spec = LoadSpecString(
      kBase +
          "phase_margin_deg_min: 30\ngain_margin_db_min: 6\ncommand_limit_v: null\n"
          "signals: {position_output: slide_m, velocity_output: slide_m_s}\n"
          "disturbances:\n"
          "  fb: {signal: sinusoid, injection: position_measurement, frequency_rad_s: 20, "
          "amplitude: 4000, units: counts}\n"
          "  fw: {signal: sinusoid, injection: command, frequency_rad_s: 20, amplitude: 0.5, "
          "units: command}\n",
      "s.yaml");
  EXPECT_FALSE(spec.command_limit_v.has_value());  // explicit null = no limit
  EXPECT_EQ(*spec.phase_margin_deg_min, 30.0);
  EXPECT_EQ(spec.signals.position_output, "slide_m");
  EXPECT_EQ(spec.signals.performance_output, "slide_m");  // defaults to the position output
  ASSERT_EQ(spec.disturbances.size(), 2u);
  const DisturbanceTest* fb = spec.FindDisturbance(DisturbanceInjection::kPositionMeasurement);
  ASSERT_NE(fb, nullptr);
  EXPECT_EQ(fb->name, "fb");
  // 4000 counts at 40000 counts/m = 0.1 m (to rounding of one division).
  EXPECT_NEAR(spec.AmplitudeInSignalUnits(*fb), 0.1, 1e-15);
  EXPECT_EQ(spec.AmplitudeInSignalUnits(*spec.FindDisturbance(DisturbanceInjection::kCommand)),
            0.5);
}

TEST(SpecDisturbancesTest, BadTestsNameTheKey) {
  const auto expect_error = [](const std::string& text, const std::string& location) {
    try {
      LoadSpecString(kBase + text, "s.yaml");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_NE(e.location().find(location), std::string::npos) << e.what();
    }
  };
  // Wrong unit for the injection point.
  expect_error("disturbances: {a: {signal: sinusoid, injection: command, frequency_rad_s: 1, "
               "amplitude: 1, units: counts}}\n",
               "disturbances.a.units");
  // Two tests at one injection point.
  expect_error("disturbances:\n  a: {signal: sinusoid, injection: command, frequency_rad_s: 1, "
               "amplitude: 1, units: command}\n  b: {signal: sinusoid, injection: command, "
               "frequency_rad_s: 2, amplitude: 1, units: command}\n",
               "disturbances.b.injection");
  expect_error("disturbances: {a: {signal: step, injection: command, frequency_rad_s: 1, "
               "amplitude: 1, units: command}}\n",
               "disturbances.a.signal");
  expect_error("gain_margin_db_min: -3\n", "gain_margin_db_min");
}

}  // namespace
}  // namespace frlq
