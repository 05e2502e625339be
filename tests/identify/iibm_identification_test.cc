// Acceptance tests of identification on the IIBM axis-1 model (issue: frequency-response
// identification). They run the shipped configs, so the data files and configs are tested too.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/input_error.h"
#include "identify/identification_config.h"
#include "identify/network_frequency_model.h"
#include "linear/frequency_response.h"
#include "model/mechanical_network.h"
#include "model/parameter_overrides.h"
#include "model/second_order_model.h"
#include "testing/iibm.h"

namespace frlq {
namespace {

// The acceptance on data (a): the calibrated model matches eq. (1) within these.
constexpr double kEq1MagnitudeToleranceDb = 0.5;
constexpr double kEq1PhaseToleranceDeg = 3.0;
// The acceptance on data (b): identifiable parameters within 3 reported sd of truth.
constexpr double kSigmaMultiple = 3.0;
// Two exact evaluations of the same linear model (complex Gaussian elimination vs the 2n x 2n
// real LU of SecondOrderFrequencyResponse vs Hessenberg state-space evaluation): only rounding
// separates them; the model's entries span 1e-4..1e7, so allow 1e-8 relative.
constexpr double kResponseRelativeTolerance = 1e-8;

std::string Source(const std::string& relative) {
  return std::string(FRLQ_SOURCE_DIR) + "/" + relative;
}

// A config with paths made absolute and results in a fresh temporary directory.
IdentificationConfig LoadShippedConfig(const std::string& name) {
  IdentificationConfig config = LoadIdentificationConfig(Source("configs/" + name));
  config.problem_directory = Source(config.problem_directory);
  config.data_file = Source(config.data_file);
  config.output_directory =
      (std::filesystem::temp_directory_path() / ("frlq_identify_test_" + name)).string();
  std::filesystem::remove_all(config.output_directory);
  return config;
}

const FittedParameter& Find(const FrequencyFitResult& fit, const std::string& name) {
  for (const auto& p : fit.parameters) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no fitted parameter " + name);
}

TEST(NetworkFrequencyModelTest, AgreesWithSecondOrderAndStateSpaceResponses) {
  const MechanicalNetwork network =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  for (const std::string output :
       {"carriage_position_m", "motor_position_m", "motor_velocity_m_s"}) {
    const NetworkFrequencyModel model(network, {"b_f", "K_belt"}, output);
    std::vector<double> omega;
    for (int k = 0; k < 60; ++k) omega.push_back(0.5 * std::pow(10.0, k / 12.0));  // 0.5..~5e4
    const auto fast = model.Evaluate(model.BaseFreeValues(), omega);
    const SecondOrderModel<double> second =
        network.AssembleSecondOrder<double>(network.nominal_parameters());
    const auto reference =
        SecondOrderFrequencyResponse<double>(second, omega, model.output_index());
    const StateSpace system = network.AssembleStateSpace();
    const Eigen::VectorXcd state_space =
        FrequencyResponse(system, Eigen::Map<const Eigen::VectorXd>(omega.data(), omega.size()),
                          system.OutputIndex(output), 0);
    for (std::size_t k = 0; k < omega.size(); ++k) {
      const std::complex<double> h(fast[k].re, fast[k].im);
      const std::complex<double> r(reference[k].real, reference[k].imag);
      EXPECT_LT(std::abs(h - r), kResponseRelativeTolerance * std::abs(r))
          << output << " " << omega[k];
      EXPECT_LT(std::abs(h - state_space[k]), 1e-6 * std::abs(state_space[k])) << output;
    }
  }
}

TEST(NetworkFrequencyModelTest, UnknownNamesAreInputErrors) {
  const MechanicalNetwork network =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  EXPECT_THROW(NetworkFrequencyModel(network, {"no_such"}, "motor_position_m"), InputError);
  EXPECT_THROW(NetworkFrequencyModel(network, {"b_f"}, "no_output"), InputError);
  EXPECT_THROW(NetworkFrequencyModel(network, {"b_f", "b_f"}, "motor_position_m"), InputError);
}

TEST(IibmIdentificationTest, CalibrationAgainstEq1) {
  const IdentificationConfig config = LoadShippedConfig("identify_iibm.yaml");
  const IdentificationOutcome out = RunIdentification(config, "test");
  ASSERT_TRUE(out.fit.converged()) << out.fit.summary.FullReport();
  // The written calibration (non-identifiable parameters at their initial values) matches eq. (1).
  EXPECT_LT(out.calibrated_max_abs_magnitude_error_db, kEq1MagnitudeToleranceDb)
      << out.summary_text;
  EXPECT_LT(out.calibrated_max_abs_phase_error_deg, kEq1PhaseToleranceDeg) << out.summary_text;
  // The belt stiffness is not determined by data below 6 Hz (belt resonance ~265 Hz).
  EXPECT_FALSE(Find(out.fit, "K_belt").identifiable);
  EXPECT_TRUE(std::isinf(Find(out.fit, "K_belt").sd));
  // The gain reconciling the model input with eq. (1)'s input is determined and reported:
  // eq. (1)'s K = 9.1095 over the raw model's 0.5425 is ~16.8.
  const FittedParameter& gain = Find(out.fit, "amplifier_gain");
  EXPECT_TRUE(gain.identifiable);
  EXPECT_GT(gain.value, 15.0);
  EXPECT_LT(gain.value, 18.5);
  EXPECT_NE(out.summary_text.find("amplifier_gain"), std::string::npos);
  EXPECT_NE(out.summary_text.find("K_belt^1 not determined"), std::string::npos);
  // Result files, and the override file round-trips through the model's reader.
  for (const char* file : {"fit.json", "summary.txt", "calibrated_parameters.yaml", "residuals.csv",
                           "provenance.json"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out.result_directory) / file))
        << file;
  }
  // One schema per concept: fit.json names its schema and version (docs/results.md).
  {
    std::ifstream fit_file(std::filesystem::path(out.result_directory) / "fit.json");
    const nlohmann::json fit_json = nlohmann::json::parse(fit_file);
    EXPECT_EQ(fit_json.at("schema"), "frlq.identification_result");
    EXPECT_EQ(fit_json.at("schema_version"), kIdentificationResultSchemaVersion);
  }
  const MechanicalNetwork network = MechanicalNetwork::LoadFile(config.ModelPath());
  const auto overrides = LoadParameterOverrides(
      (std::filesystem::path(out.result_directory) / "calibrated_parameters.yaml").string(),
      &network);
  for (const auto& [name, value] : out.calibrated) {
    ASSERT_EQ(overrides.count(name), 1u) << name;
    EXPECT_NEAR(overrides.at(name) / value, 1.0, 1e-7) << name;
  }
}

TEST(IibmIdentificationTest, SyntheticSweepRecoversTruthWithinThreeSigma) {
  const IdentificationConfig config = LoadShippedConfig("identify_iibm_synthetic.yaml");
  const IdentificationOutcome out = RunIdentification(config, "test");
  ASSERT_TRUE(out.fit.converged()) << out.fit.summary.FullReport();
  const MechanicalNetwork network = MechanicalNetwork::LoadFile(config.ModelPath());
  const auto truth = LoadParameterOverrides(
      Source("problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml"), &network);
  int identifiable = 0;
  for (const auto& p : out.fit.parameters) {
    ASSERT_EQ(truth.count(p.name), 1u) << p.name;
    if (!p.identifiable) continue;
    ++identifiable;
    EXPECT_LT(std::abs(std::log(p.value / truth.at(p.name))), kSigmaMultiple * p.theta_sd)
        << p.name << " fitted " << p.value << " truth " << truth.at(p.name) << " rel sd "
        << p.theta_sd;
  }
  // The wide band (through the ~265 Hz belt resonance) determines most parameters.
  EXPECT_GE(identifiable, 5) << out.summary_text;
  EXPECT_TRUE(Find(out.fit, "K_belt").identifiable) << out.summary_text;
  // The data's 4 outliers (problems/iibm_axis1/data/README.md) are rejected after the robust
  // fit, and fit.json lists them (the numbers above are of the fit without them).
  EXPECT_EQ(out.fit.outliers.size(), 4u) << out.summary_text;
  std::ifstream fit_file(std::filesystem::path(out.result_directory) / "fit.json");
  const nlohmann::json fit_json = nlohmann::json::parse(fit_file);
  ASSERT_EQ(fit_json.at("outliers").size(), out.fit.outliers.size());
  for (std::size_t k = 0; k < out.fit.outliers.size(); ++k) {
    EXPECT_DOUBLE_EQ(fit_json.at("outliers")[k].at("omega_rad_s").get<double>(),
                     out.fit.outliers[k].omega_rad_s);
    EXPECT_GT(std::abs(fit_json.at("outliers")[k].at("magnitude_error_db").get<double>()) +
                  std::abs(fit_json.at("outliers")[k].at("phase_error_deg").get<double>()),
              1.0)
        << "an outlier of +-6..8 dB or 20..30 deg";
  }
}

TEST(IdentificationConfigTest, ErrorsNameFileLineAndKey) {
  const std::string base =
      "output_directory: results/r\nproblem: p\nmeasured_output: y\ndata: {file: d.csv}\n"
      "free_parameters:\n  b_f: {lower: 1, upper: 10}\n";
  EXPECT_NO_THROW(ParseIdentificationConfig(base, "c.yaml"));
  try {
    ParseIdentificationConfig(base + "fits: {}\n", "c.yaml");
    ADD_FAILURE() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 7);
    EXPECT_NE(std::string(e.what()).find("fits"), std::string::npos);
  }
  EXPECT_THROW(ParseIdentificationConfig(base + "fit: {loss: square}\n", "c.yaml"), InputError);
  EXPECT_THROW(ParseIdentificationConfig(base + "fit: {starts: 0}\n", "c.yaml"), InputError);
  EXPECT_THROW(ParseIdentificationConfig("output_directory: r\nproblem: p\nmeasured_output: y\n"
                                         "data: {file: d.csv}\n"
                                         "free_parameters:\n  b_f: {lower: 10, upper: 1}\n",
                                         "c.yaml"),
               InputError);
  EXPECT_THROW(
      ParseIdentificationConfig("run_name: a/b\nproblem: p\noutput: y\ndata: {file: d.csv}\n"
                                "parameters:\n  b_f: {lower: 1, upper: 10}\n",
                                "c.yaml"),
      InputError);
  EXPECT_THROW(ParseIdentificationConfig("output_directory: r\nproblem: p\nmeasured_output: y\n"
                                         "data: {file: d.csv}\n"
                                         "free_parameters:\n  b_f: {lower: 0, upper: 10}\n",
                                         "c.yaml"),
               InputError);  // log scale needs a positive lower bound
  // Both the new key and its deprecated spelling: ambiguous.
  EXPECT_THROW(ParseIdentificationConfig(base + "output: z\n", "c.yaml"), InputError);
  EXPECT_THROW(ParseIdentificationConfig(base + "fit: {global_scan_factor: 1}\n", "c.yaml"),
               InputError);
  EXPECT_THROW(ParseIdentificationConfig(base + "fit: {global_search: simplex}\n", "c.yaml"),
               InputError);
}

TEST(IdentificationConfigTest, DeprecatedKeysStillWorkWithAWarning) {
  ::testing::internal::CaptureStderr();
  const IdentificationConfig config = ParseIdentificationConfig(
      "run_name: r\nproblem: p\noutput: y\ndata: {file: d.csv}\n"
      "parameters:\n  b_f: {lower: 1, upper: 10}\nfit: {noise_level: 0.01}\n",
      "old.yaml");
  const std::string warnings = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(config.output_directory, "results/r");
  EXPECT_EQ(config.output_name, "y");
  ASSERT_EQ(config.parameters.size(), 1u);
  EXPECT_EQ(config.fit.noise_level, 0.01);
  for (const char* expected : {"warning: old.yaml: key 'run_name' is deprecated",
                               "key 'output' is deprecated; use 'measured_output'",
                               "key 'parameters' is deprecated; use 'free_parameters'"}) {
    EXPECT_NE(warnings.find(expected), std::string::npos) << warnings;
  }
}

}  // namespace
}  // namespace frlq
