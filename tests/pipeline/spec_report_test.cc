#include "pipeline/spec_report.h"

#include "control/problem_settings.h"

#include <gtest/gtest.h>

#include "control/design_evaluator.h"
#include "model/problem.h"

namespace frlq {
namespace {

class SpecReportTest : public ::testing::Test {
 protected:
  SpecReportInputs Inputs() const {
    Problem problem = LoadProblem("problems/iibm_axis1");
    problem.truth.SetNominalParameter("amplifier_gain", 12.9);
    SpecReportInputs in;
    in.title = "test report";
    in.spec = problem.spec;
    in.truth_plant = problem.truth.AssembleStateSpace();
    in.design_model = problem.DefaultDesignModel();
    in.evaluation_options = WithProblemSettings(EvaluationOptions{}, in.spec);
    in.evaluation_options.record_time_series = true;
    in.measured_output = "motor_position_m";
    const DesignEvaluator evaluator(in.truth_plant, in.design_model, in.spec,
                                    in.evaluation_options);
    in.designs.push_back({"paper", evaluator.Evaluate(MakePaperWeights())});
    // A PD with a tiny gain cannot settle in 0.5 s: the table must say fail.
    in.designs.push_back({"slow PD", evaluator.EvaluatePd(2.0, 0.5)});
    return in;
  }
};

TEST_F(SpecReportTest, HasEveryPlotAndAPassFailTable) {
  const report::HtmlReport page = BuildSpecReport(Inputs());
  // step, command, disturbance, Bode magnitude + phase, loop gain + sensitivity
  EXPECT_EQ(page.plot_count(), 7u);
  const std::string html = page.Render();
  EXPECT_NE(html.find("settling time (±3.175 mm band)"), std::string::npos);
  EXPECT_NE(html.find("slow PD"), std::string::npos);
  EXPECT_NE(html.find("fail"), std::string::npos);
  EXPECT_NE(html.find("36 rad/s feedback-disturbance response"), std::string::npos);
}

}  // namespace
}  // namespace frlq
