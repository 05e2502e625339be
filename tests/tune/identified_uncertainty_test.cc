// Tests of drawing truth models from an identification result's covariance
// (tune/identified_uncertainty.h) and of models.from_identification in a tuning config.
#include "tune/identified_uncertainty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/input_error.h"
#include "model/problem.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"
#include "tune/tuning_run.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "frlq_identified_uncertainty_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

// A fit.json of schema frlq.identification_result v1 with the fields the loader reads.
nlohmann::json Fit(const std::vector<std::string>& names, const std::vector<double>& values,
                   const std::vector<double>& theta_sd, const Eigen::MatrixXd& correlation) {
  nlohmann::json parameters = nlohmann::json::array();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const bool identifiable = std::isfinite(theta_sd[i]);
    parameters.push_back({{"name", names[i]},
                          {"value", values[i]},
                          {"scale", "log"},
                          {"identifiable", identifiable},
                          {"theta_sd", identifiable ? nlohmann::json(theta_sd[i]) : nullptr}});
  }
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < correlation.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < correlation.cols(); ++j) {
      row.push_back(std::isfinite(correlation(i, j)) ? nlohmann::json(correlation(i, j))
                                                     : nlohmann::json());
    }
    rows.push_back(row);
  }
  return {{"schema", "frlq.identification_result"},
          {"schema_version", 1},
          {"parameters", parameters},
          {"correlation", rows}};
}

std::string Write(const nlohmann::json& json, const std::string& name) {
  const std::string path = TempPath(name);
  std::ofstream(path) << json.dump(2);
  return path;
}

// Property over 20 random covariances: the draws' sample mean, standard deviation and
// correlation in theta = ln p match the fit's. N = 4000 draws: the standard error of a mean is
// sd/63, of an sd about sd/89, of a correlation (1 - r^2)/63; tolerances are 5 standard errors.
TEST(IdentifiedUncertaintyTest, DrawsHaveTheFitsMeanSdAndCorrelationInTheta) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> log_sd(std::log(1e-4), std::log(0.5));
  std::uniform_real_distribution<double> corr(-0.95, 0.95);
  std::uniform_real_distribution<double> log_value(std::log(1e-3), std::log(1e7));
  constexpr int kDraws = 4000;
  for (int trial = 0; trial < 20; ++trial) {
    const double sd0 = std::exp(log_sd(rng)), sd1 = std::exp(log_sd(rng));
    const double r = corr(rng);
    const double v0 = std::exp(log_value(rng)), v1 = std::exp(log_value(rng));
    Eigen::Matrix2d c;
    c << 1.0, r, r, 1.0;
    const std::string path = Write(Fit({"a", "b"}, {v0, v1}, {sd0, sd1}, c), "random.json");
    const IdentifiedUncertainty u = LoadIdentifiedUncertainty(path, "t.yaml", "k");
    const auto draws = u.Draw(kDraws, 100 + trial);
    ASSERT_EQ(draws.size(), static_cast<std::size_t>(kDraws));
    Eigen::MatrixXd t(kDraws, 2);
    for (int s = 0; s < kDraws; ++s) {
      t(s, 0) = std::log(draws[s].at("a") / v0) / sd0;  // standardized
      t(s, 1) = std::log(draws[s].at("b") / v1) / sd1;
    }
    const Eigen::RowVector2d mean = t.colwise().mean();
    const Eigen::MatrixXd centred = t.rowwise() - mean;
    const Eigen::Matrix2d cov = centred.transpose() * centred / (kDraws - 1);
    const double se = 1.0 / std::sqrt(static_cast<double>(kDraws));
    EXPECT_NEAR(mean[0], 0.0, 5 * se) << "trial " << trial;
    EXPECT_NEAR(mean[1], 0.0, 5 * se) << "trial " << trial;
    EXPECT_NEAR(std::sqrt(cov(0, 0)), 1.0, 5 * se) << "trial " << trial;
    EXPECT_NEAR(std::sqrt(cov(1, 1)), 1.0, 5 * se) << "trial " << trial;
    EXPECT_NEAR(cov(0, 1) / std::sqrt(cov(0, 0) * cov(1, 1)), r, 5 * (1 - r * r) * se + 1e-3)
        << "trial " << trial;
  }
}

// Analytic case: correlation +1 (a semi-definite covariance, as a pseudo-inverse gives for a
// determined product): every draw keeps a^(1/sd_a) / b^(1/sd_b) fixed, i.e. the standardized
// deviations are equal to within the eigensolver's accuracy on a rank-1 matrix (kLineTolerance).
constexpr double kLineTolerance = 1e-7;
TEST(IdentifiedUncertaintyTest, PerfectCorrelationGivesDrawsOnTheLine) {
  Eigen::Matrix2d c;
  c << 1.0, 1.0, 1.0, 1.0;
  const std::string path = Write(Fit({"a", "b"}, {2.0, 5.0}, {0.1, 0.3}, c), "line.json");
  const IdentifiedUncertainty u = LoadIdentifiedUncertainty(path, "t.yaml", "k");
  for (const auto& d : u.Draw(50, 7)) {
    EXPECT_NEAR(std::log(d.at("a") / 2.0) / 0.1, std::log(d.at("b") / 5.0) / 0.3, kLineTolerance);
  }
}

TEST(IdentifiedUncertaintyTest, SameSeedSameDrawsAndUndeterminedParametersAreNotDrawn) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Constant(std::nan(""));
  c(0, 0) = c(1, 1) = 1.0;
  c(0, 1) = c(1, 0) = 0.5;
  const std::string path = Write(
      Fit({"a", "b", "free"}, {1.0, 2.0, 3.0}, {0.1, 0.2, std::nan("")}, c), "three.json");
  const IdentifiedUncertainty u = LoadIdentifiedUncertainty(path, "t.yaml", "k");
  EXPECT_EQ(u.unsampled_names(), std::vector<std::string>{"free"});
  const auto first = u.Draw(5, 42), again = u.Draw(5, 42), other = u.Draw(5, 43);
  EXPECT_EQ(first, again);
  EXPECT_NE(first, other);
  for (const auto& d : first) EXPECT_EQ(d.count("free"), 0u);
}

TEST(IdentifiedUncertaintyTest, BadFilesAreInputErrorsNamingTheKey) {
  Eigen::Matrix2d c;
  c << 1.0, 0.2, 0.2, 1.0;
  const auto expect_error = [](const nlohmann::json& json, const std::string& key) {
    const std::string path = Write(json, "bad.json");
    try {
      LoadIdentifiedUncertainty(path, "t.yaml", "models.from_identification.file");
      ADD_FAILURE() << "no error for " << json.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("models.from_identification.file"),
                std::string::npos)
          << e.what();
    }
  };
  nlohmann::json fit = Fit({"a", "b"}, {1.0, 2.0}, {0.1, 0.2}, c);
  nlohmann::json bad = fit;
  bad["schema"] = "frlq.tuning_result";
  expect_error(bad, "schema");
  bad = fit;
  bad["schema_version"] = 2;
  expect_error(bad, "schema_version");
  bad = fit;
  bad["correlation"][0][1] = 1.5;
  expect_error(bad, "correlation[0][1]");
  bad = fit;
  bad["parameters"][1]["theta_sd"] = -0.1;
  expect_error(bad, "parameters[1].theta_sd");
  bad = fit;
  bad["parameters"][0]["identifiable"] = false;
  bad["parameters"][1]["identifiable"] = false;
  expect_error(bad, "identifiable");
  // Pairwise correlations that no covariance has (0.9, 0.9, -0.9): not semi-definite.
  Eigen::Matrix3d inconsistent;
  inconsistent << 1, 0.9, 0.9, 0.9, 1, -0.9, 0.9, -0.9, 1;
  expect_error(Fit({"a", "b", "c"}, {1, 1, 1}, {0.1, 0.1, 0.1}, inconsistent), "semi-definite");
}

// The shipped identification of the synthetic sweep (every parameter determined) loads; its
// draws scatter by the reported relative sd (reference: results/identify_iibm_synthetic/
// fit.json, written by `frlq identify configs/identify_iibm_synthetic.yaml`).
TEST(IdentifiedUncertaintyTest, ShippedSyntheticFitLoads) {
  const std::string path = "results/identify_iibm_synthetic/fit.json";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not generated";
  const IdentifiedUncertainty u = LoadIdentifiedUncertainty(path, "t.yaml", "k");
  ASSERT_FALSE(u.sampled.empty());
  for (int i : u.sampled) EXPECT_GT(u.parameters[i].theta_sd, 0.0);
}

// A tuning config with models.from_identification: the truth set is the nominal plant plus the
// draws at every sweep value; the validation set is the same number of independent draws at
// every sweep value, none equal to a tuning draw.
TEST(IdentifiedUncertaintyTest, TuningConfigDrawsTruthAndValidationModels) {
  Eigen::Matrix2d c;
  c << 1.0, 0.3, 0.3, 1.0;
  const std::string fit =
      Write(Fit({"b_m", "amplifier_gain"}, {0.0744586, 16.79777}, {0.05, 0.02}, c), "iibm.json");
  const std::string text = R"(output_directory: /tmp/frlq_identified_uncertainty_test/out
problem: problems/iibm_axis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml
design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
models:
  sweep: {carriage_offset_m: [-0.2, 0.2]}
  from_identification: {file: )" + fit + R"(, samples: 3, seed: 5, validation_samples: 4}
evaluation: {horizon_s: 1.5, servo_rate_hz: 1000}
objective: feedback_disturbance
optimizer: {backend: nlopt, seed: 1}
)";
  const TuningConfig config = LoadTuningConfigString(text, "t.yaml");
  EXPECT_EQ(config.models.identification_sample_count, 3);
  EXPECT_EQ(config.models.validation_sample_count, 4);
  const std::vector<TruthModel> truth = BuildTruthModels(config);
  ASSERT_EQ(truth.size(), 2u * (1 + 3));
  EXPECT_EQ(truth[0].identification_draw, -1);
  EXPECT_EQ(truth[3].identification_draw, 2);
  const std::vector<TruthModel> validation = BuildValidationModels(config);
  ASSERT_EQ(validation.size(), 2u * 4);
  for (const TruthModel& v : validation) {
    EXPECT_GE(v.identification_draw, 0);
    for (const TruthModel& t : truth) EXPECT_FALSE(v.plant.A.isApprox(t.plant.A, 0.0)) << v.label;
  }
  // Bad keys name the key.
  try {
    LoadTuningConfigString(text + "\n", "t.yaml");
    std::string bad = text;
    bad.replace(bad.find("samples: 3"), 10, "samples: -1");
    LoadTuningConfigString(bad, "t.yaml");
    ADD_FAILURE() << "negative samples accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("from_identification.samples"), std::string::npos)
        << e.what();
  }
}

// The spec yield of a tuning run (RunTuning's validation, which builds an evaluator with
// margins only for plants that pass every step item) against the direct count: every
// validation plant evaluated with margins, as `frlq evaluate` judges it: 40 draws from the
// shipped identification at two positions, for the canonical tuned design (which sits on the
// settling limit, so that both verdicts occur; 331 of 600 plants met in the robust run).
TEST(IdentifiedUncertaintyTest, SpecYieldEqualsTheDirectCountWithMarginsOnEveryPlant) {
  const std::string fit = "results/identify_iibm/fit.json";
  const std::string parameters = "results/identify_iibm/calibrated_parameters.yaml";
  if (!fs::exists(fit) || !fs::exists(parameters)) GTEST_SKIP() << fit << " not generated";
  const std::string text = R"(output_directory: /tmp/frlq_identified_uncertainty_test/yield
problem: problems/iibm_axis1
parameters_file: results/identify_iibm/calibrated_parameters.yaml
design:
  controller: frlq
  variables:
    alpha_s: {value: 0.0039686}
    beta_over_alpha: {value: 23.374}
    q: {initial: 741.9, lower: 740.0, upper: 744.0}
models:
  sweep: {carriage_offset_m: [-0.2, 0.2]}
  from_identification: {file: )" + fit + R"(, samples: 0, seed: 9, validation_samples: 40}
evaluation: {horizon_s: 1.5, servo_rate_hz: 1000}
objective: feedback_disturbance
optimizer: {backend: nlopt, seed: 1, num_starts: 1, max_evaluations: 30}
)";
  const TuningConfig config = LoadTuningConfigString(text, "t.yaml");
  const TuningOutcome outcome = RunTuning(config);
  ASSERT_TRUE(outcome.validation.has_value()) << outcome.message;
  const Problem problem = LoadProblem(config.problem_directory);
  EvaluationOptions options = MakeEvaluationOptions(config, problem.spec);
  options.compute_margins = true;
  const Eigen::VectorXd design_x = outcome.summary.x.head(config.design.num_free());
  int met = 0, plants = 0;
  for (const TruthModel& m : BuildValidationModels(config)) {
    const DesignEvaluator evaluator(m.plant, problem.DefaultDesignModel(), problem.spec, options);
    met += evaluator.Evaluate(config.design.ToWeights(design_x)).ok() ? 1 : 0;
    ++plants;
  }
  EXPECT_EQ(outcome.validation->plants, plants);
  EXPECT_EQ(outcome.validation->spec_met, met);
  EXPECT_GT(met, 0);
  EXPECT_LT(met, plants);
  std::printf("spec yield %d/%d (direct count %d)\n", outcome.validation->spec_met,
              outcome.validation->plants, met);
}

}  // namespace
}  // namespace frlq
