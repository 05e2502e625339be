// Tests of evaluate as a library (pipeline/evaluation_config.h, evaluation_run.h) and of the one
// verdict: the same design on the same model meets the spec in `frlq evaluate`, `frlq tune`,
// `frlq run` and in the JSON `frlq batch` reads, or in none of them.
#include "pipeline/evaluation_run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "control/design_evaluation_json.h"
#include "core/input_error.h"
#include "model/problem.h"
#include "pipeline/evaluation_config.h"
#include "pipeline/main_job.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;

// A parameter file that brings the raw model to eq. (1) (the values of
// results/identify_iibm/calibrated_parameters.yaml as regenerated at commit 9df67ac, rounded to
// 4 digits), so that some designs meet the spec and some do not.
std::string GainFile() {
  const fs::path path = fs::temp_directory_path() / "frlq_evaluation_run_test_gain.yaml";
  std::ofstream(path) << "parameters:\n  amplifier_gain: 16.80\n  b_m: 0.07446\n"
                         "  b_f: 0.1076\n  L_a: 1.0e-5\n";
  return path.string();
}

std::string EvaluationText(const std::string& designs, const std::string& extra = "") {
  return "output_directory: " + (fs::temp_directory_path() / "frlq_evaluation_run_test").string() +
         "\nproblem: problems/iibm_axis1\nparameters_file: " + GainFile() +
         "\nevaluation: {servo_rate_hz: 1000, horizon_s: 1.5}\n"
         "pd: {gains: {kp_per_m: 40, kd_per_m_s: 2}}\ndesigns:\n" +
         designs + extra;
}

TEST(EvaluationConfigTest, NewAndDeprecatedNamesLoadTheSameConfig) {
  const EvaluationConfig now = LoadEvaluationConfigString(
      EvaluationText("  - {name: a, alpha_s: 0.02, beta_s: 0.2, r: 1, q: 1000}\n"), "new.yaml");
  const EvaluationConfig old = LoadEvaluationConfigString(
      "output: /tmp/x\nproblem: problems/iibm_axis1\nparameter_overrides: f.yaml\n"
      "controller: {implementation: sampled_data, servo_rate_hz: 1000, discretization: zoh}\n"
      "simulation: {horizon_s: 1.5}\n"
      "pd: {kp: {min: 5, max: 50, count: 3}, kd: {min: 0.1, max: 10, count: 3}, "
      "target_settling_s: 0.4, max_overshoot: 0.001}\n"
      "designs: [{name: a, alpha: 0.02, beta: 0.2, r: 1, q: 1000}]\n",
      "old.yaml");
  EXPECT_EQ(old.output_directory, "/tmp/x");
  EXPECT_EQ(old.parameters_file, "f.yaml");
  EXPECT_EQ(old.evaluation.servo_rate_hz, now.evaluation.servo_rate_hz);
  EXPECT_EQ(old.evaluation.horizon_s, now.evaluation.horizon_s);
  EXPECT_EQ(old.designs.at(0).alpha_s, now.designs.at(0).alpha_s);
  EXPECT_EQ(old.designs.at(0).beta_s, now.designs.at(0).beta_s);
  EXPECT_FALSE(old.pd.fixed());
  EXPECT_EQ(old.pd.kp_grid.count, 3);
  EXPECT_EQ(old.pd.max_overshoot_fraction, 0.001);
  // Disturbance tests belong to the problem: an evaluate config cannot redefine them.
  try {
    LoadEvaluationConfigString(
        EvaluationText("  - {name: a, alpha_s: 0.02, beta_s: 0.2, r: 1, q: 1000}\n",
                       "disturbances: {frequency_rad_s: 36}\n"),
        "d.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "disturbances") << e.what();
  }
}

TEST(FillTemplateTest, ReplacesPointersAndNamesMissingOnes) {
  const nlohmann::json data = {{"a", {{"x", 3.14159265}, {"s", "text"}, {"n", nullptr}}},
                               {"ok", true}};
  EXPECT_EQ(FillTemplate("x={{/a/x|3}} s={{/a/s}} n={{/a/n}} ok={{/ok}}", data, "t.md"),
            "x=3.14 s=text n=n/a ok=true");
  EXPECT_EQ(FillTemplate("no placeholders", data, "t.md"), "no placeholders");
  try {
    FillTemplate("line 1\n{{/a/missing}}", data, "t.md");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.md");
    EXPECT_EQ(e.value(), "/a/missing");
    EXPECT_EQ(e.line(), 2);
  }
  EXPECT_THROW(FillTemplate("{{/a/x|0}}", data, "t.md"), InputError);
  EXPECT_THROW(FillTemplate("{{/a/x", data, "t.md"), InputError);
}

TEST(EvaluationRunTest, ResultHasOneSchemaAndUnitsInEveryColumn) {
  const EvaluationConfig config = LoadEvaluationConfigString(
      EvaluationText("  - {name: reference, alpha_s: 0.02, beta_s: 0.2, r: 1, q: 1000}\n"),
      "e.yaml");
  const EvaluationOutcome outcome = RunEvaluation(config);
  ASSERT_EQ(outcome.models.size(), 3u);  // design_model, truth, truth_calibrated
  const nlohmann::json json = outcome.ToJson(config);
  EXPECT_EQ(json.at("schema"), "frlq.evaluation_result");
  EXPECT_EQ(json.at("schema_version"), kEvaluationResultSchemaVersion);
  const nlohmann::json& e = json.at("models").at("truth_calibrated").at("designs").at("reference");
  EXPECT_EQ(e.at("evaluation").at("schema"), "frlq.design_evaluation");
  EXPECT_TRUE(e.at("evaluation").at("step").contains("peak_command_v"));
  EXPECT_TRUE(e.contains("filter_form_gains"));  // first-order weight on a 2-state model
  // The PD is its own baseline: ratio 1.
  EXPECT_DOUBLE_EQ(json.at("models")
                       .at("truth")
                       .at("designs")
                       .at("pd")
                       .at("feedback_disturbance_ratio_to_pd")
                       .get<double>(),
                   1.0);
  // metrics.csv: every column name but the identifiers and dimensionless ones carries a unit.
  const std::string csv = outcome.MetricsCsv();
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* unitless : {"peak_command,", "overshoot_pct", "settling_s,", ",kp,", "disk_alpha"}) {
    EXPECT_EQ(header.find(unitless), std::string::npos) << header;
  }
  EXPECT_NE(header.find("peak_command_v"), std::string::npos);
  EXPECT_NE(header.find("overshoot_fraction"), std::string::npos);
}

// The one verdict. For seeded random designs (FRLQ weights and PD gains spread across designs
// that meet the spec and designs that do not), the verdict of `frlq evaluate` (the library run),
// of `frlq tune` (TuningProblem::EvaluateInDetail at that design), of `frlq run` (its report
// evaluator) and of the JSON `frlq batch` reads (/spec_met of the one evaluation schema) agree,
// and both verdicts occur.
TEST(VerdictTest, EvaluateTuneRunAndBatchAgreeOnEveryDesign) {
  // The draws cover the region where the tuned designs of this model lie (small alpha, large
  // beta/alpha, moderate q); the paper's weights (settling ~1 s, too slow) are a sure "not met".
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> log_alpha(std::log(0.002), std::log(0.006));
  std::uniform_real_distribution<double> log_ratio(std::log(15.0), std::log(40.0));
  std::uniform_real_distribution<double> log_q(std::log(500.0), std::log(5000.0));
  // Besides the paper's weights, the tuned first-order design of results/tune_iibm_frlq (9df67ac),
  // which meets the spec on this model: both verdicts occur.
  std::string designs =
      "  - {name: paper, alpha_s: 0.02, beta_s: 0.2, r: 1, q: 1000}\n"
      "  - {name: tuned, alpha_s: 0.005933, beta_s: 0.07815, r: 1, q: 882.5}\n";
  std::vector<EvaluationDesign> drawn = {{"paper", 0.02, 0.2, 1.0, 1000.0},
                                         {"tuned", 0.005933, 0.07815, 1.0, 882.5}};
  constexpr int kDesigns = 8;
  for (int i = 2; i < kDesigns; ++i) {
    EvaluationDesign d{"d" + std::to_string(i), std::exp(log_alpha(rng)), 0.0, 1.0,
                       std::exp(log_q(rng))};
    d.beta_s = d.alpha_s * std::exp(log_ratio(rng));
    drawn.push_back(d);
    designs += "  - {name: " + d.name + ", alpha_s: " + std::to_string(d.alpha_s) +
               ", beta_s: " + std::to_string(d.beta_s) + ", r: 1, q: " + std::to_string(d.q) +
               "}\n";
  }
  const EvaluationConfig config =
      LoadEvaluationConfigString(EvaluationText(designs), "verdict.yaml");
  const EvaluationOutcome evaluated = RunEvaluation(config);
  const EvaluatedModel& calibrated = evaluated.models.at(2);
  ASSERT_EQ(calibrated.name, "truth_calibrated");

  // tune: the same problem, parameters and evaluation settings; one truth model (no sweep).
  const std::string tune_text = "output_directory: /tmp/frlq_verdict_tune\n"
                                "problem: problems/iibm_axis1\nparameters_file: " +
                                GainFile() +
                                "\ndesign:\n  controller: frlq\n  variables:\n"
                                "    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: "
                                "log}\n    beta_over_alpha: {initial: 10, lower: 1.5, upper: 300, "
                                "scale: log}\n    q: {initial: 1000, lower: 1, upper: 1.0e7, "
                                "scale: log}\nevaluation: {servo_rate_hz: 1000, horizon_s: 1.5}\n"
                                "objective: feedback_disturbance\noptimizer: {backend: nlopt}\n";
  const TuningConfig tune_config = LoadTuningConfigString(tune_text, "verdict_tune.yaml");
  const std::vector<TruthModel> models = BuildTruthModels(tune_config);
  ASSERT_EQ(models.size(), 1u);
  const Problem problem = LoadProblem("problems/iibm_axis1");
  TuningProblem tuning(tune_config, models, problem.DefaultDesignModel(), problem.spec);

  // run: the report step's evaluator on the calibrated model.
  const DesignEvaluator run = MakeRunEvaluator(models[0].plant, problem.DefaultDesignModel(),
                                               problem.spec, tune_config.evaluation);

  int met = 0;
  for (const EvaluationDesign& d : drawn) {
    const EvaluatedDesign* from_evaluate = nullptr;
    for (const EvaluatedDesign& e : calibrated.designs) {
      if (e.name == d.name) from_evaluate = &e;
    }
    ASSERT_NE(from_evaluate, nullptr);
    const bool evaluate_verdict = from_evaluate->evaluation.ok();

    const Eigen::VectorXd x = tune_config.design.ToOptimizer(
        {{"alpha_s", d.alpha_s}, {"beta_over_alpha", d.beta_s / d.alpha_s}, {"q", d.q}, {"r", 1.0}});
    const std::vector<DesignEvaluation> tuned = tuning.EvaluateInDetail(x);
    ASSERT_EQ(tuned.size(), 1u);
    const bool tune_verdict = tuned[0].ok();

    const bool run_verdict = run.Evaluate(MakePaperWeights(d.alpha_s, d.beta_s, d.r, d.q)).ok();
    const bool batch_verdict = ToJson(tuned[0]).at("spec_met").get<bool>() &&
                               evaluated.ToJson(config)
                                   .at("models")
                                   .at("truth_calibrated")
                                   .at("designs")
                                   .at(d.name)
                                   .at("evaluation")
                                   .at("spec_met")
                                   .get<bool>();

    EXPECT_EQ(tune_verdict, evaluate_verdict) << d.name << ": " << tuned[0].message;
    EXPECT_EQ(run_verdict, evaluate_verdict) << d.name;
    EXPECT_EQ(batch_verdict, evaluate_verdict) << d.name;
    met += evaluate_verdict ? 1 : 0;
  }
  // Both verdicts occur: the paper's weights settle too slowly, the tuned design meets the spec.
  EXPECT_GE(met, 1);
  EXPECT_LT(met, kDesigns);
}

}  // namespace
}  // namespace frlq
