// Tests of the tuning layer: design space, tuning problem, both backends on one problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "control/frlq_synthesis.h"
#include "core/input_error.h"
#include "model/problem.h"
#include "tune/design_space.h"
#include "tune/finite_difference.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"
#include "tune/tuning_run.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// A small, fast tuning problem on the IIBM truth model at the centre of stroke. The amplifier
// gain 12.9 brings the raw Table 1 model to eq. (1)'s velocity constant (problems/iibm_axis1/
// README.md); the shipped configs use the identified calibration instead.
std::string Config(const std::string& backend, const std::string& formulation,
                   const std::string& extra_design = "") {
  return R"(output_directory: /tmp/frlq_tuning_test
problem: problems/iibm_axis1
parameter_values: {amplifier_gain: 12.9}
design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.002, upper: 0.2, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 100.0, scale: log}
    q: {initial: 1000.0, lower: 10.0, upper: 1.0e6, scale: log}
)" + extra_design +
         R"(
models: {sweep: {carriage_offset_m: [0.0]}}
evaluation: {horizon_s: 1.5, servo_rate_hz: 1000}
objective: feedback_disturbance
constraints:
  settling_time_s: spec
  overshoot_fraction_max: spec
  steady_state_error_max_m: spec
  command_limit_v: 10.0
formulation: )" +
         formulation + R"(
optimizer:
  backend: )" +
         backend + R"(
  seed: 3
  num_starts: 2
  max_evaluations: 6000
  nlopt: {global_algorithm: ISRES, local_algorithm: COBYLA, global_max_evaluations: 1200,
          local_max_evaluations: 800}
  ipopt: {tol: 1.0e-7, acceptable_tol: 1.0e-5, max_iter: 150}
)";
}

TEST(DesignSpaceTest, LogScaleMapsTheUnitIntervalGeometrically) {
  const TuningConfig config = LoadTuningConfigString(Config("nlopt", "metrics"), "t.yaml");
  const DesignSpace& space = config.design;
  ASSERT_EQ(space.num_free(), 3);
  // Midpoint of [0.002, 0.2] on a log scale is the geometric mean 0.02.
  const auto values = space.ToPhysical(Eigen::Vector3d(0.5, 0.0, 1.0));
  EXPECT_NEAR(values.at("alpha_s"), 0.02, 1e-15);
  EXPECT_NEAR(values.at("beta_over_alpha"), 1.5, 1e-13);
  EXPECT_NEAR(values.at("q"), 1.0e6, 1e-6);
  EXPECT_DOUBLE_EQ(values.at("r"), 1.0);  // fixed by default
  // Round trip.
  const Eigen::VectorXd x = space.ToOptimizer(values);
  EXPECT_NEAR(x[0], 0.5, 1e-14);
  EXPECT_NEAR(x[2], 1.0, 1e-14);
  const FrlqWeights w = space.ToWeights(Eigen::Vector3d(0.5, 0.0, 1.0));
  const auto& section = std::get<FirstOrderWeightSection>(w.input.sections.at(0));
  EXPECT_NEAR(section.beta_s, 0.03, 1e-14);  // beta = alpha * beta/alpha
}

TEST(DesignSpaceTest, BadVariablesAreInputErrorsNamingTheKey) {
  const auto expect_error = [](const std::string& design, const std::string& key) {
    const std::string text = "controller: frlq\nvariables:\n" + design;
    try {
      DesignSpace::FromYaml(YamlView::LoadString(text, "d.yaml"));
      ADD_FAILURE() << "no error for " << design;
    } catch (const InputError& e) {
      EXPECT_NE(e.location().find(key), std::string::npos) << e.what();
    }
  };
  const std::string ok_q = "  q: {value: 1000}\n";
  expect_error("  alpha_s: {value: 0.02}\n  beta_over_alpha: {value: 0.5}\n" + ok_q,
               "beta_over_alpha");
  expect_error(
      "  alpha_s: {initial: 0.02, lower: 0.1, upper: 0.01}\n  beta_over_alpha: "
      "{value: 10}\n" +
          ok_q,
      "alpha_s.upper");
  expect_error(
      "  alpha_s: {initial: 0.5, lower: 0.01, upper: 0.1}\n  beta_over_alpha: "
      "{value: 10}\n" +
          ok_q,
      "alpha_s.initial");
  expect_error(
      "  alpha_s: {initial: 0.02, lower: 0.0, upper: 0.1}\n  beta_over_alpha: "
      "{value: 10}\n" +
          ok_q,
      "alpha_s.lower");
  expect_error(
      "  alpha_s: {value: 0.02}\n  beta_over_alpha: {value: 10}\n" + ok_q + "  gamma: {value: 1}\n",
      "variables.gamma");
  expect_error("  alpha_s: {value: 0.02}\n  beta_over_alpha: {value: 10}\n", "variables.q");
}

// The peak command (a maximum over samples) is refused; the settling time (exact gradients,
// tune/tuning_problem.h) is admitted.
TEST(TuningConfigTest, IpoptRefusesANonSmoothObjective) {
  const auto with_objective = [](const std::string& objective) {
    std::string text = Config("ipopt", "sampled");
    return text.replace(text.find("objective: feedback_disturbance"),
                        std::string("objective: feedback_disturbance").size(),
                        "objective: " + objective);
  };
  EXPECT_THROW(LoadTuningConfigString(with_objective("peak_command"), "t.yaml"), InputError);
  EXPECT_EQ(LoadTuningConfigString(with_objective("settling_time"), "t.yaml").objective,
            TuningObjective::kSettlingTime);
}

// Property: only q/r² matters. Scaling r by c and q by c² leaves the FRLQ gain unchanged, which
// is why the shipped configs fix r (a free r would make the search degenerate).
TEST(DesignSpaceTest, GainDependsOnlyOnQOverRSquared) {
  const StateSpace design = MakePaperDesignModel();
  const FrlqSynthesis a = SynthesizeFrlq(design, MakePaperWeights(0.02, 0.2, 1.0, 1000.0));
  const FrlqSynthesis b = SynthesizeFrlq(design, MakePaperWeights(0.02, 0.2, 3.0, 9000.0));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((a.K - b.K).norm(), 1e-8 * a.K.norm());
}

class TuningBackendsTest : public ::testing::Test {
 protected:
  static TuningOutcome Run(const std::string& backend, const std::string& formulation) {
    return RunTuning(LoadTuningConfigString(Config(backend, formulation), "t.yaml"));
  }
};

// Both backends on the same problem (minimize the 36 rad/s feedback-disturbance response subject
// to the step spec and a 10 V command limit), both with the sampled constraints (the default),
// find spec-compliant designs whose objective values agree (issue 10 item 4). Tolerance: 1 %,
// the issue's; measured on the canonical configs: 3e-7 (first order), 0.24 % (first order +
// peak, NLopt at its budget). With the metric constraints NLopt stalled 28 % above Ipopt.
constexpr double kBackendAgreement = 0.01;

TEST_F(TuningBackendsTest, NloptAndIpoptAgreeAndMeetTheSpec) {
  const TuningOutcome nlopt = Run("nlopt", "sampled");
  const TuningOutcome ipopt = Run("ipopt", "sampled");
  // On this problem (not a canonical config) COBYLA creeps along the settling constraint: with
  // 800 or 4000 local evaluations start 0 still improves by more than the polishing tolerance
  // when its budget ends (measured 2026-12-18: f 1.69859 at 800, 1.69858 at 4000), so the NLopt
  // run is not_converged, reported as such (a budget stop is not convergence). What this test
  // claims is the agreement of the two backends' best designs and that both meet the spec;
  // Ipopt must converge. The canonical configs, where both converge, are
  // tests/tune/backend_agreement_test.cc's.
  ASSERT_TRUE(nlopt.status == TuningStatus::kSpecMet || nlopt.status == TuningStatus::kNotConverged)
      << ToString(nlopt.status) << "\n" << nlopt.summary.FullReport();
  ASSERT_TRUE(nlopt.spec_met_on_all_models && nlopt.constraints_met_on_all_models)
      << nlopt.message;
  if (nlopt.status == TuningStatus::kNotConverged) {
    EXPECT_EQ(nlopt.summary.termination, TerminationType::kMaxEvaluations);
    EXPECT_NE(nlopt.message.find("not shown to be the optimum"), std::string::npos) << nlopt.message;
  }
  ASSERT_EQ(ipopt.status, TuningStatus::kSpecMet) << ipopt.summary.FullReport();
  const double a = nlopt.worst_objective_metric;
  const double b = ipopt.worst_objective_metric;
  EXPECT_LT(std::abs(a - b) / std::min(a, b), kBackendAgreement)
      << "nlopt " << a << " m, ipopt " << b << " m";
  std::printf("backend agreement: nlopt %.9g m, ipopt %.9g m, relative difference %.2e (limit %.0e)\n",
              a, b, std::abs(a - b) / std::min(a, b), kBackendAgreement);
  // The paper's weights (the initial point, objective_reference) answer the disturbance less but
  // settle too slowly (~0.96 s): meeting the 0.5 s spec costs disturbance rejection, so both
  // optima lie above the initial value, on the settling constraint.
  EXPECT_GT(a, nlopt.objective_reference);
  EXPECT_GT(b, ipopt.objective_reference);
  for (const TuningOutcome* outcome : {&nlopt, &ipopt}) {
    for (const DesignEvaluation& e : outcome->evaluations) {
      ASSERT_TRUE(e.step.settling_time_absolute_s.has_value());
      EXPECT_GT(*e.step.settling_time_absolute_s, 0.45) << "settling constraint not active";
    }
  }
}

// A stop on a budget is not convergence (issue 10 item 4): with Ipopt held to 3 iterations the
// run ends not_converged whatever its best design's spec verdict, which is kept apart in
// spec_met_on_all_models and named in the message; result.json carries the refused-evaluation
// count (the 5 % warning is not exercised by this test).
TEST_F(TuningBackendsTest, BudgetStopIsNotConvergedAndKeepsTheSpecVerdictApart) {
  std::string text = Config("ipopt", "sampled");
  const std::string budget = "max_iter: 150";
  ASSERT_NE(text.find(budget), std::string::npos);
  text.replace(text.find(budget), budget.size(), "max_iter: 3");
  const TuningOutcome outcome = RunTuning(LoadTuningConfigString(text, "t.yaml"));
  EXPECT_EQ(outcome.status, TuningStatus::kNotConverged) << outcome.summary.FullReport();
  EXPECT_STREQ(ToString(outcome.status), "not_converged");
  EXPECT_EQ(outcome.summary.termination, TerminationType::kMaxEvaluations);
  EXPECT_FALSE(outcome.spec_met());
  EXPECT_NE(outcome.message.find("not shown to be the optimum"), std::string::npos);
  EXPECT_NE(outcome.message.find(outcome.spec_met_on_all_models ? "meets the spec"
                                                                : "violates the spec"),
            std::string::npos)
      << outcome.message;
  EXPECT_GE(outcome.refused_evaluations, 0);
  EXPECT_LE(outcome.refused_evaluations,
            static_cast<std::int64_t>(outcome.summary.history.size()));
  const nlohmann::json json = outcome.ToJson(LoadTuningConfigString(text, "t.yaml"));
  EXPECT_EQ(json.at("status"), "not_converged");
  EXPECT_EQ(json.at("spec_met").get<bool>(), outcome.spec_met_on_all_models);
  EXPECT_EQ(json.at("refused_evaluations").get<std::int64_t>(), outcome.refused_evaluations);
}

// The Ipopt formulation is smooth: finite-difference gradients with steps h and h/4 agree, so
// the finite differences (optimizer.gradients: finite_difference) are accurate too. The exact
// gradients Ipopt uses by default are checked against finite differences in
// tuning_problem_test.cc.
TEST(TuningProblemTest, SampledFormulationGradientsAreConsistentAcrossSteps) {
  const TuningConfig config = LoadTuningConfigString(Config("ipopt", "sampled"), "t.yaml");
  const std::vector<TruthModel> models = BuildTruthModels(config);
  Problem problem = LoadProblem(config.problem_directory);
  TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
  const Eigen::VectorXd x = tuning.initial_point();
  const auto objective = [&](const Eigen::VectorXd& p) {
    return Eigen::VectorXd::Constant(1, tuning.Evaluate(p).objective);
  };
  const Eigen::VectorXd f0 = objective(x);
  FiniteDifferenceOptions coarse, fine;
  coarse.relative_step = 1e-4;
  fine.relative_step = 2.5e-5;
  const Eigen::MatrixXd g1 =
      ComputeFiniteDifferenceJacobian(objective, x, f0, tuning.lower_bounds(),
                                      tuning.upper_bounds(), coarse)
          .jacobian;
  const Eigen::MatrixXd g2 =
      ComputeFiniteDifferenceJacobian(objective, x, f0, tuning.lower_bounds(),
                                      tuning.upper_bounds(), fine)
          .jacobian;
  // Central differences: error O(h²); a 4× smaller step changes the estimate by < 1e-4 relative
  // when the function is smooth at this scale.
  constexpr double kStepConsistency = 1e-4;
  EXPECT_LT((g1 - g2).norm(), kStepConsistency * g1.norm()) << g1 << "\n" << g2;
  EXPECT_GT(g1.norm(), 0.0);
}

TEST(TuningProblemTest, UnstableOrUnsynthesizableDesignsAreInfiniteNotSilentNumbers) {
  const TuningConfig config = LoadTuningConfigString(Config("nlopt", "metrics"), "t.yaml");
  const std::vector<TruthModel> models = BuildTruthModels(config);
  Problem problem = LoadProblem(config.problem_directory);
  TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
  // q at its upper bound and the smallest alpha: a high-bandwidth design that the 13th-order
  // model's belt and structure modes destabilize or that violates the limits; every value is
  // either finite or +inf, never NaN.
  const ProblemEvaluation e = tuning.Evaluate(Eigen::Vector3d(0.0, 1.0, 1.0));
  EXPECT_FALSE(std::isnan(e.objective));
  for (Eigen::Index i = 0; i < e.constraints.size(); ++i)
    EXPECT_FALSE(std::isnan(e.constraints[i]));
}

}  // namespace
}  // namespace frlq
