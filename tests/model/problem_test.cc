// Problem directories, spec, design models and parameter overrides.
#include "model/problem.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/result_directory.h"
#include "model/design_model.h"
#include "model/modes.h"
#include "model/parameter_overrides.h"
#include "model/spec.h"
#include "testing/iibm.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;

fs::path TemporaryDirectory(const std::string& name) {
  const fs::path path = fs::temp_directory_path() /
                        ("frlq_model_test_" + name + "_" +
                         std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(path);
  fs::create_directories(path);
  return path;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(ProblemTest, IibmProblemLoads) {
  const Problem problem = testing::LoadIibmProblem();
  EXPECT_EQ(problem.truth.num_states(), 13);
  EXPECT_EQ(problem.default_design_model, "rounded");
  ASSERT_EQ(problem.design_models.count("exact"), 1u);
  const StateSpace& rounded = problem.DefaultDesignModel();
  EXPECT_EQ(rounded.A(1, 1), -25.0);
  EXPECT_EQ(rounded.B(1, 0), 9.0);
  const StateSpace& exact = problem.design_models.at("exact");
  EXPECT_EQ(exact.A(1, 1), -25.133);
  EXPECT_EQ(exact.B(1, 0), 9.1095);
  EXPECT_EQ(exact.state_names,
            (std::vector<std::string>{"carriage_position_m", "carriage_velocity_m_s"}));
  // Eq. (1)'s velocity constant 9.1095/25.133, through the same routine as the truth model.
  const LowFrequencyGain gain = ComputeLowFrequencyGain(exact, 0);
  ASSERT_EQ(gain.status, LowFrequencyGainStatus::kOk);
  EXPECT_NEAR(gain.velocity_constant, 9.1095 / 25.133, 1e-12);
  EXPECT_NEAR(gain.equivalent_pole_rad_s, 25.133, 1e-9);  // exact for b/(s(s+a))
  EXPECT_NEAR(gain.equivalent_gain, 9.1095, 1e-9);
  // Spec: 1/8 in = 3.175 mm (the paper's "31.7 mm" is a slip), 20000 counts ~ 0.5588 m.
  EXPECT_DOUBLE_EQ(problem.spec.travel_m, 0.5588);
  EXPECT_DOUBLE_EQ(problem.spec.settling_band_m, 0.125 * 0.0254);
  // The 10 V command limit is a documented assumption of spec.yaml (the paper states none).
  ASSERT_TRUE(problem.spec.command_limit_v.has_value());
  EXPECT_EQ(*problem.spec.command_limit_v, 10.0);
  EXPECT_EQ(problem.spec.signals.position_output, "carriage_position_m");
  ASSERT_NE(problem.spec.FindDisturbance(DisturbanceInjection::kPositionMeasurement), nullptr);
  EXPECT_EQ(problem.spec.FindDisturbance(DisturbanceInjection::kPositionMeasurement)->frequency_rad_s,
            36.0);
  EXPECT_NEAR(problem.spec.counts_per_metre * 0.5588, 20000.0, 1e-3);
  std::string error;
  EXPECT_TRUE(problem.spec.IsValid(&error)) << error;
}

TEST(ProblemTest, MissingFileIsNamed) {
  const fs::path directory = TemporaryDirectory("missing");
  fs::copy_file(testing::IibmProblemFile("model.yaml"), directory / "model.yaml");
  fs::copy_file(testing::IibmProblemFile("spec.yaml"), directory / "spec.yaml");
  try {
    LoadProblem(directory.string());
    FAIL() << "loaded a problem without design_model.yaml";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("design_model.yaml"), std::string::npos) << e.what();
  }
  fs::remove_all(directory);
}

TEST(SpecTest, ValidationNamesTheField) {
  // No numeric defaults: a default-constructed spec names no problem and is invalid.
  std::string error;
  EXPECT_FALSE(Spec{}.IsValid(&error));
  EXPECT_NE(error.find("travel_m"), std::string::npos) << error;
  Spec spec = LoadSpecString(
      "travel_m: 0.5\nsettling_time_s: 0.5\nsettling_band_m: 3e-3\novershoot_fraction_max: "
      "0.05\nsteady_state_error_max_m: 3e-3\ncounts_per_metre: 1000\n",
      "spec_inline.yaml");
  EXPECT_TRUE(spec.IsValid(&error)) << error;
  spec.settling_band_m = 1.0;  // wider than the travel
  EXPECT_FALSE(spec.IsValid(&error));
  EXPECT_NE(error.find("settling_band_m"), std::string::npos) << error;
  const std::string bad =
      "travel_m: 0.5588\nsettling_time_s: -1\nsettling_band_m: 3e-3\novershoot_fraction_max: "
      "0.05\nsteady_state_error_max_m: 3e-3\ncounts_per_metre: 1000\n";
  try {
    LoadSpecString(bad, "spec_inline.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "settling_time_s");
    EXPECT_EQ(e.value(), "-1");
  }
  EXPECT_THROW(LoadSpecString(bad + "travle_m: 1\n", "spec_inline.yaml"), InputError);
  const Spec limited = LoadSpecString(
      "travel_m: 0.5\nsettling_time_s: 0.5\nsettling_band_m: 3e-3\novershoot_fraction_max: "
      "0.05\nsteady_state_error_max_m: 3e-3\ncommand_limit_v: 10\ncounts_per_metre: 1000\n",
      "spec_inline.yaml");
  ASSERT_TRUE(limited.command_limit_v.has_value());
  EXPECT_EQ(*limited.command_limit_v, 10.0);
}

TEST(DesignModelTest, BadShapesAndDefaultRejected) {
  const std::string good =
      "default: a\nmodels:\n  a: {A: [[0, 1], [0, -2]], B: [[0], [1]], C: [[1, 0]]}\n";
  EXPECT_EQ(LoadDesignModelsString(good, "d.yaml").models.at("a").D.rows(), 1);
  try {
    LoadDesignModelsString(
        "default: a\nmodels:\n  a: {A: [[0, 1], [0, -2]], B: [[0]], C: [[1, 0]]}\n", "d.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "models.a.B");
  }
  try {
    LoadDesignModelsString("default: b\n" + good.substr(good.find("models")), "d.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "default");
    EXPECT_EQ(e.value(), "b");
  }
}

TEST(ParameterOverridesTest, AppliedByNameAndValidated) {
  const fs::path directory = TemporaryDirectory("overrides");
  const MechanicalNetwork network =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  const fs::path good = directory / "good.yaml";
  WriteText(good, FormatParameterOverrides({{"amplifier_gain", 12.9}, {"b_f", 40.0}}, "test"));
  const Eigen::VectorXd p = ApplyParameterOverrides(network, good.string());
  EXPECT_EQ(p[network.ParameterIndex("amplifier_gain")], 12.9);
  EXPECT_EQ(p[network.ParameterIndex("b_f")], 40.0);
  EXPECT_EQ(p[network.ParameterIndex("M")], 14.97);
  // Amplifier gain scales the velocity constant linearly.
  const double base = ComputeLowFrequencyGain(network.AssembleStateSpace(), 0).velocity_constant;
  Eigen::VectorXd gain_only = network.nominal_parameters();
  gain_only[network.ParameterIndex("amplifier_gain")] = 12.9;
  EXPECT_NEAR(ComputeLowFrequencyGain(network.AssembleStateSpace(gain_only), 0).velocity_constant,
              12.9 * base, 1e-9 * base);

  const fs::path unknown = directory / "unknown.yaml";
  WriteText(unknown, "parameters:\n  b_friction: 3\n");
  try {
    ApplyParameterOverrides(network, unknown.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), unknown.string());
    EXPECT_EQ(e.location(), "parameters.b_friction");
  }
  const fs::path unphysical = directory / "unphysical.yaml";
  WriteText(unphysical, "parameters:\n  M: -1\n");
  EXPECT_THROW(ApplyParameterOverrides(network, unphysical.string()), InputError);
  const fs::path wrong_key = directory / "wrong_key.yaml";
  WriteText(wrong_key, "parameter:\n  M: 1\n");
  EXPECT_THROW(ApplyParameterOverrides(network, wrong_key.string()), InputError);

  const Problem problem = LoadProblem(testing::IibmProblemDirectory(), good.string());
  EXPECT_EQ(problem.truth.nominal_parameters()[network.ParameterIndex("b_f")], 40.0);
  fs::remove_all(directory);
}

}  // namespace
}  // namespace frlq
