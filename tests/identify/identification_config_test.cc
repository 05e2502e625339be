// RunIdentification end to end on a generated data file of the two-mass belt drive
// (tests/data/identify/two_mass_belt_drive.yaml) in a band below the belt mode, where the data
// determine only the sums J_m + r^2 M_L and b_m + r^2 b_L (issue 9, items 3 and 4):
//   - the combinations are reported as sums, with values within 3 sd of the truth's;
//   - calibrated_parameters.yaml (undetermined directions moved back to the initial values)
//     reproduces the data as well as the fit does;
//   - the prior acting along the undetermined directions only leaves determined parameters
//     where the data put them (the fit with prior_weight 0.01 and 0 agree within 0.1 sd).
// A phase declared in the wrong unit is refused as bad input before any fit.
#include "identify/identification_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/input_error.h"
#include "identify/network_frequency_model.h"
#include "model/mechanical_network.h"
#include "testing/synthetic_frequency_data.h"

namespace frlq {
namespace {

constexpr double kSigmaMultiple = 3.0;
// "As well as the fit": RMS errors within 1 % (and 1e-3 dB / 1e-2 deg absolute).
constexpr double kReproductionRelative = 0.01;

const std::string kModelDirectory = std::string(FRLQ_SOURCE_DIR) + "/tests/data/identify";
const std::vector<std::string> kFree = {"J_m", "M_L", "k_belt", "b_m", "b_L"};
// Truth: J_m and M_L moved in opposite directions (their sum J_m + r^2 M_L = 4.3e-3 vs 4e-3).
const std::vector<double> kTruth = {2.6e-3, 4.25, 1.5e7, 1.3e-3, 1.6};
constexpr double kRadius = 0.02;

std::filesystem::path TempDir(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("frlq_identify_config_" + name);
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
  return path;
}

std::string WriteData(const std::filesystem::path& dir, double high_hz) {
  const NetworkFrequencyModel model(
      MechanicalNetwork::LoadFile(kModelDirectory + "/two_mass_belt_drive.yaml"), kFree,
      "motor_velocity_rad_s");
  const FrequencyData data = testing::MakeSyntheticData(
      model, kTruth, testing::LogSpacedOmega(0.1, high_hz, 120), 0.02, 0, 5);
  const std::string path = (dir / "sweep.csv").string();
  std::ofstream out(path);
  out.precision(12);
  out << "freq_hz,re,im\n";
  for (std::size_t k = 0; k < data.size(); ++k) {
    out << data.omega_rad_s[k] / (2 * std::numbers::pi) << "," << data.response[k].real() << ","
        << data.response[k].imag() << "\n";
  }
  return path;
}

std::string Config(const std::filesystem::path& dir, const std::string& data,
                   double prior_weight) {
  return "output_directory: " + (dir / ("out" + std::to_string(prior_weight))).string() +
         "\nproblem: " + kModelDirectory +
         "\nmodel_file: two_mass_belt_drive.yaml\nmeasured_output: motor_velocity_rad_s\n"
         "data: {file: " + data + "}\n"
         "free_parameters:\n"
         "  J_m: {lower: 1.0e-5, upper: 1.0}\n"
         "  M_L: {lower: 0.01, upper: 1000}\n"
         "  k_belt: {lower: 1.0e4, upper: 1.0e10}\n"
         "  b_m: {lower: 1.0e-6, upper: 1.0}\n"
         "  b_L: {lower: 1.0e-3, upper: 1000}\n"
         "fit: {prior_weight: " + std::to_string(prior_weight) + "}\n"
         "calibration: {unidentifiable: initial}\n";
}

const DeterminedCombination* FindSum(const FrequencyFitResult& fit, const std::string& a,
                                     const std::string& b) {
  for (const auto& c : fit.combinations) {
    if (c.form == DeterminedCombination::Form::kSum && c.parameters.size() == 2 &&
        ((c.parameters[0] == a && c.parameters[1] == b) ||
         (c.parameters[0] == b && c.parameters[1] == a))) {
      return &c;
    }
  }
  return nullptr;
}

// The 0.1-20 Hz band bounds k_belt from one side only and sees the inertia and friction splits
// only together with it: the combinations must be the sums J_m + r^2 M_L and b_m + r^2 b_L
// (never a product such as J_m * M_L^0.5, which an undetermined direction mixed with k_belt
// gave before), and the calibration must move the undetermined directions to the initial
// values (not fall back to the fitted ones) while reproducing the data.
TEST(IdentificationConfigTest, LowBandReportsSumsAndCalibrationKeepsThem) {
  const auto dir = TempDir("low_band");
  const std::string data = WriteData(dir, 20.0);  // belt antiresonance ~280 Hz
  const IdentificationOutcome out =
      RunIdentification(ParseIdentificationConfig(Config(dir, data, 0.01), "two_mass.yaml"),
                        "test");
  const FrequencyFitResult& fit = out.fit;
  EXPECT_EQ(fit.status, FitStatus::kOk) << out.summary_text;
  for (const auto& p : fit.parameters) {
    if (p.name == "J_m" || p.name == "M_L" || p.name == "k_belt") {
      EXPECT_FALSE(p.identifiable) << p.name << "\n" << out.summary_text;
    }
  }
  const DeterminedCombination* inertia = FindSum(fit, "J_m", "M_L");
  ASSERT_NE(inertia, nullptr) << out.summary_text;
  // Value in the units of the first member: J_m + c M_L with c ~ r^2.
  const double c = inertia->parameters[0] == "J_m" ? inertia->coefficients[1]
                                                   : 1.0 / inertia->coefficients[1];
  EXPECT_NEAR(c, kRadius * kRadius, 0.05 * kRadius * kRadius) << out.summary_text;
  const double truth = inertia->parameters[0] == "J_m" ? kTruth[0] + c * kTruth[1]
                                                       : kTruth[1] + kTruth[0] / c;
  EXPECT_LT(std::abs(inertia->value - truth), kSigmaMultiple * inertia->sd)
      << inertia->expression << " = " << inertia->value << " truth " << truth << " sd "
      << inertia->sd << "\n"
      << out.summary_text;
  const DeterminedCombination* friction = FindSum(fit, "b_m", "b_L");
  ASSERT_NE(friction, nullptr) << out.summary_text;
  const double friction_truth = friction->parameters[0] == "b_m"
                                    ? kTruth[3] + friction->coefficients[1] * kTruth[4]
                                    : kTruth[4] + kTruth[3] / friction->coefficients[1];
  EXPECT_LT(std::abs(friction->value - friction_truth), kSigmaMultiple * friction->sd)
      << friction->expression << "\n" << out.summary_text;
  for (const auto& c : fit.combinations) {
    EXPECT_EQ(c.form, DeterminedCombination::Form::kSum) << c.expression << "\n"
                                                         << out.summary_text;
    for (const auto& name : c.parameters) EXPECT_NE(name, "k_belt") << c.expression;
  }
  // The calibration moved the undetermined directions (no fallback to the fitted values)...
  for (const auto& w : out.warnings) {
    EXPECT_EQ(w.find("holds the fitted values instead"), std::string::npos) << w;
  }
  for (std::size_t i = 0; i < out.calibrated.size(); ++i) {
    if (out.calibrated[i].first == "k_belt") {
      EXPECT_NEAR(out.calibrated[i].second, 2.0e7, 0.05 * 2.0e7) << out.summary_text;
    }
  }
  // ... and the written calibration reproduces the data as well as the fit.
  EXPECT_LE(out.calibrated_rms_magnitude_error_db,
            (1 + kReproductionRelative) * fit.rms_magnitude_error_db + 1e-3)
      << out.summary_text;
  EXPECT_LE(out.calibrated_rms_phase_error_deg,
            (1 + kReproductionRelative) * fit.rms_phase_error_deg + 1e-2)
      << out.summary_text;
}

// With and without the prior, on a band-limited and a wide-band set, every determined parameter
// and every determined combination stays within 0.1 of its sd.
TEST(IdentificationConfigTest, PriorDoesNotMoveWhatTheDataDetermine) {
  for (const double high_hz : {20.0, 500.0}) {  // band-limited and wide-band
    const auto dir = TempDir("prior_" + std::to_string(static_cast<int>(high_hz)));
    const std::string data = WriteData(dir, high_hz);
    const IdentificationOutcome with_prior = RunIdentification(
        ParseIdentificationConfig(Config(dir, data, 0.01), "prior.yaml"), "test");
    const IdentificationOutcome without = RunIdentification(
        ParseIdentificationConfig(Config(dir, data, 0.0), "noprior.yaml"), "test");
    for (std::size_t i = 0; i < with_prior.fit.parameters.size(); ++i) {
      const FittedParameter& a = with_prior.fit.parameters[i];
      const FittedParameter& b = without.fit.parameters[i];
      if (!b.identifiable) continue;
      EXPECT_TRUE(a.identifiable) << a.name;
      EXPECT_LT(std::abs(std::log(a.value / b.value)), 0.1 * b.theta_sd)
          << a.name << " at " << high_hz << " Hz: with prior " << a.value << ", without "
          << b.value << ", rel sd " << b.theta_sd;
    }
    // Determined combinations are unmoved too (on the band-limited set there are some).
    int compared = 0;
    for (const auto& ca : with_prior.fit.combinations) {
      for (const auto& cb : without.fit.combinations) {
        if (ca.expression.substr(0, 3) != cb.expression.substr(0, 3) || ca.form != cb.form) {
          continue;
        }
        EXPECT_LT(std::abs(ca.value - cb.value), 0.1 * cb.sd) << ca.expression;
        ++compared;
      }
    }
    if (high_hz < 100.0) EXPECT_GT(compared, 0) << with_prior.summary_text;
  }
}

TEST(IdentificationConfigTest, PhaseInTheWrongUnitIsABadInput) {
  const auto dir = TempDir("phase_unit");
  const std::string path = (dir / "deg.csv").string();
  std::ofstream out(path);
  out << "frequency_hz,magnitude_db,phase_deg\n";
  for (int k = 1; k <= 20; ++k) out << k << "," << -20.0 * std::log10(k) << "," << -91 - k << "\n";
  out.close();
  std::string config = Config(dir, path, 0.01);
  config.replace(config.find("data: {file: "), 0, "");
  config = config.substr(0, config.find("data: {")) + "data: {file: " + path +
           ", phase_unit: rad}\n" + config.substr(config.find("free_parameters"));
  try {
    RunIdentification(ParseIdentificationConfig(config, "unit.yaml"), "test");
    ADD_FAILURE() << "degrees declared as radians accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("look like degrees"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace frlq
