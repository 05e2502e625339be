// EvaluationRunOptions::progress (issue 13 item 6): one report before each design evaluation on
// each model and one before the disturbance simulation, counting to the total, and the same
// outcome as without a callback.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "pipeline/evaluation_config.h"
#include "pipeline/evaluation_run.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;

// Fixed PD gains (no grid search) keep the run short.
EvaluationConfig Config(int num_designs, std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> log_factor(-0.5, 0.5);
  std::string designs;
  for (int i = 0; i < num_designs; ++i) {
    designs += "  - {name: d" + std::to_string(i) +
               ", alpha_s: " + std::to_string(0.02 * std::exp(log_factor(generator))) +
               ", beta_s: 0.2, r: 1, q: " + std::to_string(1000 * std::exp(log_factor(generator))) +
               "}\n";
  }
  return LoadEvaluationConfigString(
      "output_directory: " + (fs::temp_directory_path() / "frlq_evaluation_progress_test").string() +
          "\nproblem: problems/iibm_axis1\nevaluation: {servo_rate_hz: 1000, horizon_s: 1.0}\n"
          "pd: {gains: {kp_per_m: 40, kd_per_m_s: 2}}\ndesigns:\n" + designs,
      "progress.yaml");
}

TEST(EvaluationRunProgressTest, CountsEveryEvaluationAndChangesNothing) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const int num_designs = 1 + static_cast<int>(seed % 3);
    const EvaluationConfig config = Config(num_designs, seed);
    const std::vector<EvaluationDesign> table(config.designs.begin(),
                                              config.designs.begin() + (seed % 2 ? 1 : 0));
    std::vector<EvaluationProgress> reports;
    EvaluationRunOptions options;
    options.progress = [&reports](const EvaluationProgress& p) { reports.push_back(p); };
    const EvaluationOutcome watched = RunEvaluation(config, table, options);
    const EvaluationOutcome plain = RunEvaluation(config, table);
    EXPECT_EQ(watched.ToJson(config).dump(), plain.ToJson(config).dump());

    const int models = static_cast<int>(plain.models.size());  // no parameters_file: 2
    const int total = models * (1 + num_designs + static_cast<int>(table.size()));
    ASSERT_EQ(static_cast<int>(reports.size()), total + 1);  // + the disturbance simulation
    for (int k = 0; k < total; ++k) {
      EXPECT_EQ(reports[k].done, k);
      EXPECT_EQ(reports[k].total, total);
      EXPECT_FALSE(reports[k].design.empty());
      EXPECT_EQ(reports[k].model, plain.models[k / (total / models)].name);
    }
    EXPECT_EQ(reports.front().stage, "PD baseline");
    EXPECT_EQ(reports[1].stage, "design");
    EXPECT_EQ(reports.back().stage, "disturbance simulation");
    EXPECT_EQ(reports.back().done, total);
  }
}

TEST(EvaluationRunProgressTest, AnExceptionOfTheCallbackLeavesTheRun) {
  const EvaluationConfig config = Config(2, 7);
  EvaluationRunOptions options;
  options.progress = [](const EvaluationProgress& p) {
    if (p.done == 2) throw std::runtime_error("stop");
  };
  EXPECT_THROW(RunEvaluation(config, {}, options), std::runtime_error);
}

}  // namespace
}  // namespace frlq
