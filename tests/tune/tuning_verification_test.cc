// Tests of the tuning run's global verification: the design part the sample sees is the
// optimizer's problem without the epigraph variable (property over random designs), the sample of
// a run stopped early at a poor point finds better feasible designs (sample_better, written to
// result.json, summary.txt and landscape.csv), same seed -> identical result, the landscape's
// axes in physical units. Small problems (raw IIBM model, two truth models, a few dozen samples)
// so that the tests stay fast.
#include "tune/tuning_verification.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/provenance.h"
#include "core/yaml_view.h"
#include "model/problem.h"
#include "tune/latin_hypercube.h"
#include "tune/tuning_run.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;

// The box is around the feasible sliver of the raw model's design space (in the wide box of
// tuning_test.cc, 0.3 % of a 4000-point sample is feasible; here about 8 %).
std::string Config(
    const std::string& output, const std::string& optimizer, const std::string& verification,
    const std::string& initial = "{alpha_s: 0.00457, beta_over_alpha: 13.86, q: 577.0}") {
  const YamlView start = YamlView::LoadString(initial, "initial");
  const auto at = [&start](const char* name) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", start.GetDouble(name, 0.0));
    return std::string(text);
  };
  return "output_directory: " + output + R"(
problem: problems/iibm_axis1
parameter_values: {amplifier_gain: 12.9}
design:
  controller: frlq
  variables:
    alpha_s: {initial: )" +
         at("alpha_s") + R"(, lower: 0.003, upper: 0.008, scale: log}
    beta_over_alpha: {initial: )" +
         at("beta_over_alpha") + R"(, lower: 8.0, upper: 25.0, scale: log}
    q: {initial: )" +
         at("q") + R"(, lower: 200.0, upper: 1500.0, scale: log}
models: {sweep: {carriage_offset_m: [-0.2, 0.2]}}
evaluation: {horizon_s: 1.5, servo_rate_hz: 1000}
objective: feedback_disturbance
constraints: {command_limit_v: 10.0}
optimizer: )" +
         optimizer + "\n" + verification + "\n";
}

const char* kTinyBudget =
    "{backend: nlopt, seed: 1, num_starts: 1, max_evaluations: 2,\n"
    "            nlopt: {global_algorithm: none, local_algorithm: COBYLA}}";

TEST(TuningVerificationTest, DesignPartIsTheOptimizersProblemWithoutTheEpigraph) {
  const TuningConfig config = LoadTuningConfigString(
      Config("/tmp/frlq_tuning_verification_unused", kTinyBudget, ""), "v.yaml");
  const std::vector<TruthModel> models = BuildTruthModels(config);
  ASSERT_EQ(models.size(), 2u);
  Problem problem = LoadProblem(config.problem_directory);
  TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
  ASSERT_TRUE(tuning.uses_epigraph());
  ASSERT_EQ(tuning.num_design_constraints() + 2, tuning.num_constraints());
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int draw = 0; draw < 20; ++draw) {
    const Eigen::Vector3d d(unit(rng), unit(rng), unit(rng));
    const ProblemEvaluation part = tuning.EvaluateDesign(d);
    ASSERT_EQ(part.constraints.size(), tuning.num_design_constraints());
    if (!std::isfinite(part.objective)) continue;
    // At the smallest feasible epigraph value t = worst case, Evaluate gives the same objective,
    // the same spec rows, and epigraph rows f_m - t <= 0 with the worst one exactly 0.
    Eigen::Vector4d x;
    x << d, part.objective;
    if (part.objective > tuning.upper_bounds()[3]) continue;  // t beyond its bound
    const ProblemEvaluation full = tuning.Evaluate(x);
    EXPECT_EQ(full.objective, part.objective);
    EXPECT_EQ(full.constraints.head(part.constraints.size()), part.constraints);
    const Eigen::Vector2d epigraph = full.constraints.tail(2);
    EXPECT_LE(epigraph.maxCoeff(), 0.0);
    EXPECT_EQ(epigraph.maxCoeff(), 0.0);
    ++checked;
  }
  EXPECT_GE(checked, 10);  // most random designs of this box are stable, with t within bounds
}

// The worst feasible design of a Latin-hypercube scan (physical values as a YAML map): a feasible
// but poor start.
std::string WorstFeasibleDesign(const TuningConfig& config) {
  const std::vector<TruthModel> models = BuildTruthModels(config);
  Problem problem = LoadProblem(config.problem_directory);
  TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
  const Eigen::MatrixXd scan = LatinHypercubeSample(3, 64, 77);
  double worst = -1.0;
  Eigen::VectorXd worst_x;
  for (int k = 0; k < scan.cols(); ++k) {
    const ProblemEvaluation e = tuning.EvaluateDesign(scan.col(k));
    const bool feasible = std::isfinite(e.objective) &&
                          (e.constraints.size() == 0 ||
                           e.constraints.maxCoeff() <= config.optimizer.constraint_tolerance);
    if (feasible && e.objective > worst) {
      worst = e.objective;
      worst_x = scan.col(k);
    }
  }
  if (worst_x.size() == 0) return "";
  std::string yaml = "{";
  for (const auto& [name, value] : config.design.ToPhysical(worst_x)) {
    char entry[96];
    std::snprintf(entry, sizeof entry, "%s: %.17g, ", name.c_str(), value);
    yaml += entry;
  }
  return yaml.substr(0, yaml.size() - 2) + "}";
}

TEST(TuningVerificationTest, RunStoppedEarlyIsReportedAsSampleBetterInEveryResultFile) {
  const std::string output = (fs::temp_directory_path() / "frlq_tuning_verification_test").string();
  fs::remove_all(output);
  const std::string verification =
      "verification: {samples: 48, seed: 3, landscape: [alpha_s, q], landscape_points: 5}";
  const std::string start = WorstFeasibleDesign(
      LoadTuningConfigString(Config(output, kTinyBudget, verification), "v.yaml"));
  ASSERT_FALSE(start.empty()) << "no feasible design in the scan";
  const TuningConfig config =
      LoadTuningConfigString(Config(output, kTinyBudget, verification, start), "v.yaml");
  const TuningOutcome outcome = RunTuning(config);
  // Two evaluations of a local search from a feasible but poor design: a stop on the budget at a
  // poor point, not an optimum; the sample must find feasible designs better by more than the
  // tolerance.
  EXPECT_EQ(outcome.summary.termination, TerminationType::kMaxEvaluations);
  ASSERT_TRUE(outcome.verification.has_value());
  const TuningVerification& v = *outcome.verification;
  std::printf("%s\n", v.BriefReport().c_str());
  EXPECT_EQ(v.summary.verdict, VerificationVerdict::kSampleBetter) << v.BriefReport();
  EXPECT_GT(v.summary.feasible_samples, 0);
  EXPECT_EQ(v.summary.samples, 48);
  EXPECT_EQ(v.summary.dimension, 3);  // the design variables only, no epigraph
  EXPECT_EQ(v.summary.constraint_tolerance, config.optimizer.constraint_tolerance);
  EXPECT_TRUE(v.summary.optimizer.feasible);
  EXPECT_GT(v.summary.relative_gap, 1e-3);

  Provenance provenance = Provenance::Now("test", config.path, config.text);
  WriteTuningResults(config, outcome, provenance);
  std::ifstream result_file(output + "/result.json");
  const nlohmann::json result = nlohmann::json::parse(result_file);
  const nlohmann::json& j = result.at("verification");
  EXPECT_EQ(j.at("verdict"), "sample_better");
  EXPECT_EQ(j.at("samples"), 48);
  EXPECT_EQ(j.at("seed"), 3);
  EXPECT_EQ(j.at("feasible_samples"), v.summary.feasible_samples);
  EXPECT_DOUBLE_EQ(j.at("constraint_tolerance").get<double>(),
                   config.optimizer.constraint_tolerance);
  EXPECT_DOUBLE_EQ(j.at("objective_tolerance").get<double>(), 1e-3);
  EXPECT_EQ(j.at("objective_unit"), "m");
  ASSERT_TRUE(j.at("best_sample_design").is_object());
  EXPECT_TRUE(j.at("best_sample_design").contains("q"));
  EXPECT_NEAR(j.at("best_sample_objective_value").get<double>(),
              v.summary.best_sample.objective * outcome.objective_reference, 1e-15);
  EXPECT_EQ(j.at("landscape").at("variables"), nlohmann::json({"alpha_s", "q"}));
  EXPECT_EQ(j.at("landscape").at("scales"), nlohmann::json({"log", "log"}));
  // The landscape is judged by the same rule against the same optimizer point.
  const double grid_best = v.landscape->BestFeasibleObjective();
  EXPECT_EQ(
      j.at("landscape").at("verdict"),
      ToString(JudgeAgainstOptimizer(v.summary.optimizer, grid_best, v.summary.objective_tolerance)
                   .verdict));
  EXPECT_EQ(j.at("landscape").at("feasible_points"), v.landscape->FeasibleCount());
  EXPECT_NE(j.at("line").get<std::string>().find("landscape over alpha_s x q"), std::string::npos);
  EXPECT_NE(j.at("line").get<std::string>().find("weak evidence"), std::string::npos)
      << "fewer than kFewFeasibleSamples feasible samples must be called weak evidence";

  std::stringstream summary;
  summary << std::ifstream(output + "/summary.txt").rdbuf();
  EXPECT_NE(summary.str().find("verification: sample_better"), std::string::npos);

  // landscape.csv: 5 x 5 rows, alpha_s slowest; the axes span the variables' bounds.
  std::ifstream csv(output + "/landscape.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "alpha_s,q,objective_relative,objective_value,max_constraint_violation,feasible");
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(std::stod(field));
    ASSERT_EQ(row.size(), 6u) << line;
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 25u);
  EXPECT_NEAR(rows.front()[0], 0.003, 1e-15);
  EXPECT_NEAR(rows.front()[1], 200.0, 1e-12);
  EXPECT_NEAR(rows.back()[0], 0.008, 1e-15);
  EXPECT_NEAR(rows.back()[1], 1500.0, 1e-12);
  EXPECT_NEAR(rows[2][1], std::sqrt(200.0 * 1500.0), 1e-9);  // the log-scale middle
  for (const auto& row : rows) {
    if (row[5] == 1.0) EXPECT_LE(row[4], config.optimizer.constraint_tolerance);
    if (std::isfinite(row[2])) EXPECT_NEAR(row[3], row[2] * outcome.objective_reference, 1e-15);
  }
  fs::remove_all(output);
}

TEST(TuningVerificationTest, ConvergedOptimumIsNotBeatenBySamples) {
  const TuningConfig config = LoadTuningConfigString(
      Config("/tmp/frlq_tuning_verification_unused",
             "{backend: nlopt, seed: 1, num_starts: 1, max_evaluations: 4000,\n"
             "  nlopt: {global_algorithm: ISRES, local_algorithm: COBYLA,\n"
             "          global_max_evaluations: 800, local_max_evaluations: 1000}}",
             "verification: {samples: 256, seed: 1, landscape_points: 0}"),
      "v.yaml");
  const TuningOutcome outcome = RunTuning(config);
  ASSERT_TRUE(outcome.verification.has_value());
  const TuningVerification& v = *outcome.verification;
  std::printf("%s\n%s\n", outcome.summary.BriefReport().c_str(), v.BriefReport().c_str());
  EXPECT_EQ(outcome.summary.termination, TerminationType::kConverged);
  EXPECT_EQ(v.summary.verdict, VerificationVerdict::kOptimizerBest);
  EXPECT_GT(v.summary.feasible_samples, 0);
  EXPECT_LT(v.summary.relative_gap, 0.0);  // every feasible sample is worse
  EXPECT_FALSE(v.landscape.has_value());   // landscape_points: 0
  // The optimizer's objective as the verification re-evaluated it is the run's.
  EXPECT_NEAR(v.summary.optimizer.objective * v.objective_reference, outcome.worst_objective_metric,
              1e-9 * outcome.worst_objective_metric);
}

TEST(TuningVerificationTest, SameSeedGivesTheSameVerification) {
  const TuningConfig config =
      LoadTuningConfigString(Config("/tmp/frlq_tuning_verification_unused", kTinyBudget,
                                    "verification: {samples: 24, seed: 8, landscape_points: 3}"),
                             "v.yaml");
  const std::vector<TruthModel> models = BuildTruthModels(config);
  Problem problem = LoadProblem(config.problem_directory);
  TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
  const Eigen::VectorXd x = tuning.initial_point();
  nlohmann::json a = VerifyTuning(config, tuning, x).ToJson();
  nlohmann::json b = VerifyTuning(config, tuning, x).ToJson();
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("wall_time_s");  // the only values that may differ
    j->erase("line");         // it quotes the wall time
    (*j)["landscape"].erase("wall_time_s");
  }
  EXPECT_EQ(a, b);
  // Without named variables the landscape is over the first two free ones.
  EXPECT_EQ(a.at("landscape").at("variables"), nlohmann::json({"alpha_s", "beta_over_alpha"}));
  EXPECT_EQ(a.at("landscape").at("points_per_axis"), 3);
}

}  // namespace
}  // namespace frlq
