#include "pipeline/spec_report.h"

#include "control/problem_settings.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "control/design_evaluation_json.h"
#include "control/design_evaluator.h"
#include "model/problem.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

constexpr double kMaxDrawnPhaseStepDeg = 40.0;

// The chart specs the page embeds (var frlqChartSpecs = [...]; see report/html_report.cc).
nlohmann::json ChartSpecs(const std::string& html) {
  const std::string start = "var frlqChartSpecs = ";
  const std::size_t begin = html.find(start);
  const std::size_t end = html.find("];\n</script>", begin);
  if (begin == std::string::npos || end == std::string::npos) return nlohmann::json::array();
  return nlohmann::json::parse(html.substr(begin + start.size(), end + 1 - begin - start.size()));
}

const nlohmann::json* ChartTitled(const nlohmann::json& specs, const std::string& prefix) {
  for (const nlohmann::json& spec : specs) {
    if (spec["title"].get<std::string>().rfind(prefix, 0) == 0) return &spec;
  }
  return nullptr;
}

class SpecReportTest : public ::testing::Test {
 protected:
  SpecReportInputs Inputs() const {
    Problem problem = LoadProblem("problems/iibm_axis1");
    in_raw_ = problem.truth.AssembleStateSpace();
    problem.truth.SetNominalParameter("amplifier_gain", 12.9);
    SpecReportInputs in;
    in.title = "test report";
    in.spec = problem.spec;
    in.phase_margin_deg_min = problem.spec.phase_margin_deg_min;
    in.gain_margin_db_min = problem.spec.gain_margin_db_min;
    in.truth_plant = problem.truth.AssembleStateSpace();
    in.raw_truth_plant = in_raw_;
    in.design_model = problem.DefaultDesignModel();
    in.evaluation_options = WithProblemSettings(EvaluationOptions{}, in.spec);
    in.evaluation_options.record_time_series = true;
    in.measured_output = "motor_position_m";
    const DesignEvaluator evaluator(in.truth_plant, in.design_model, in.spec,
                                    in.evaluation_options);
    in.designs.push_back({"paper", evaluator.Evaluate(MakePaperWeights())});
    // A PD with a tiny gain cannot settle in 0.5 s: the table must say fail.
    in.designs.push_back({"slow PD", evaluator.EvaluatePd(2.0, 0.5)});
    FrlqWeights peak = MakePaperWeights(0.01, 0.1, 1.0, 800.0);
    peak.input.sections.push_back(MakePeakSection(150.0, 4.0, 0.05));
    in.designs.push_back({"peak weight", evaluator.Evaluate(peak)});
    return in;
  }
  mutable StateSpace in_raw_;
};

TEST_F(SpecReportTest, HasEveryPlotAndTheSections) {
  const report::HtmlReport page = BuildSpecReport(Inputs());
  // weight magnitude + phase, step, tracking error, command, disturbance, Bode magnitude +
  // phase, loop gain + sensitivity
  EXPECT_EQ(page.plot_count(), 10u);
  const std::string html = page.Render();
  EXPECT_NE(html.find("Settling into ±3.175 mm"), std::string::npos);
  EXPECT_NE(html.find("slow PD"), std::string::npos);
  EXPECT_NE(html.find("36 rad/s feedback-disturbance test"), std::string::npos);
  EXPECT_NE(html.find("<caption>Design parameters (physical units)</caption>"), std::string::npos);
  EXPECT_NE(html.find("<td>section 2: ω (centre)</td><td>150</td><td>rad/s</td>"),
            std::string::npos);  // the peak section's row
  EXPECT_NE(html.find("<td>α (alpha)</td><td>0.02</td><td>s</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>Kp</td><td>2</td><td>V/m</td>"), std::string::npos);
  EXPECT_NE(html.find("State-feedback gains"), std::string::npos);
}

// One row per design, one cell per item, and each badge states the verdict the evaluation JSON
// (what result.json carries) states.
TEST_F(SpecReportTest, MatrixHasOneVerdictCellPerDesignAndItemAsTheJsonStates) {
  const SpecReportInputs in = Inputs();
  const std::string html = BuildSpecReport(in).Render();
  const std::size_t table_begin = html.find("<table class=\"report-table\">");
  const std::size_t table_end = html.find("</table>", table_begin);
  const std::string matrix = html.substr(table_begin, table_end - table_begin);
  const std::vector<std::pair<std::string, std::string>> items = {
      {"settling time", "settled_in_time"}, {"overshoot", "overshoot_ok"},
      {"steady-state error", "steady_state_ok"}, {"peak command", "command_limit_ok"},
      {"phase margin", "phase_margin_ok"}, {"gain margin", "gain_margin_ok"}};
  const std::regex row_regex("<tr>(.*?)</tr>");
  const std::regex cell_regex("<td( class=\"status-(pass|fail|info)\")?( title=\"([^\"]*)\")?>");
  std::vector<std::string> rows;
  for (auto it = std::sregex_iterator(matrix.begin(), matrix.end(), row_regex);
       it != std::sregex_iterator(); ++it) {
    if ((*it)[1].str().find("<td") != std::string::npos) rows.push_back((*it)[1].str());
  }
  ASSERT_EQ(rows.size(), in.designs.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const nlohmann::json e = ToJson(in.designs[r].evaluation);
    std::vector<std::smatch> cells;
    for (auto it = std::sregex_iterator(rows[r].begin(), rows[r].end(), cell_regex);
         it != std::sregex_iterator(); ++it) {
      cells.push_back(*it);
    }
    ASSERT_EQ(cells.size(), 2u + 8u) << "design, overall and 8 items";
    EXPECT_EQ(cells[1][2].str(), e["spec_met"].get<bool>() ? "pass" : "fail");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const bool verdict = e["spec_check"][items[i].second].get<bool>();
      EXPECT_EQ(cells[2 + i][2].str(), verdict ? "pass" : "fail")
          << in.designs[r].label << " / " << items[i].first;
      EXPECT_NE(cells[2 + i][4].str().find("limit"), std::string::npos) << "hover text";
    }
  }
  // The slow PD misses the settling time; its hover gives a negative margin or "not settled".
  EXPECT_FALSE(ToJson(in.designs[1].evaluation)["spec_check"]["settled_in_time"].get<bool>());
}

TEST_F(SpecReportTest, ErrorPlotBandIsTheSpecBand) {
  const SpecReportInputs in = Inputs();
  const nlohmann::json specs = ChartSpecs(BuildSpecReport(in).Render());
  const nlohmann::json* error = ChartTitled(specs, "Tracking error near the target");
  ASSERT_NE(error, nullptr);
  const double band_mm = 1e3 * in.spec.settling_band_m;
  int band_sides = 0;
  for (const nlohmann::json& d : (*error)["datasets"]) {
    const std::string kind = d["kind"];
    if (kind != "bandLower" && kind != "bandUpper") continue;
    ++band_sides;
    EXPECT_DOUBLE_EQ(d["x"][0].get<double>(), in.spec.settling_time_s);
    for (const nlohmann::json& y : d["y"]) {
      EXPECT_DOUBLE_EQ(y.get<double>(), kind == "bandLower" ? -band_mm : band_mm);
    }
  }
  EXPECT_EQ(band_sides, 2);
  EXPECT_DOUBLE_EQ((*error)["yRange"][1].get<double>(), 4.0 * band_mm);
  EXPECT_EQ((*error)["yLabel"].get<std::string>().find("[mm]") != std::string::npos, true);
}

TEST_F(SpecReportTest, PhaseCurvesHaveNoWrapJumpsAndEveryAxisHasUnits) {
  const nlohmann::json specs = ChartSpecs(BuildSpecReport(Inputs()).Render());
  const nlohmann::json* phase = ChartTitled(specs, "Phase");
  ASSERT_NE(phase, nullptr);
  int curves = 0;
  for (const nlohmann::json& d : (*phase)["datasets"]) {
    if (d["kind"] != "line" && d["kind"] != "dashed") continue;
    ++curves;
    const nlohmann::json& y = d["y"];
    for (std::size_t i = 1; i < y.size(); ++i) {
      if (y[i].is_null() || y[i - 1].is_null()) continue;
      // The refinement's step (20 deg) plus what downsampling to the embedded points may merge;
      // the sampled-then-unwrapped curves this replaced jumped 124-178 deg near 184 and 262 Hz.
      ASSERT_LE(std::abs(y[i].get<double>() - y[i - 1].get<double>()), kMaxDrawnPhaseStepDeg)
          << d["label"] << " at " << d["x"][i];
    }
  }
  EXPECT_EQ(curves, 3);  // design model, nominal and calibrated truth
  const std::regex unit(R"(\[[^\]]+\])");
  for (const nlohmann::json& spec : specs) {
    EXPECT_TRUE(std::regex_search(spec["xLabel"].get<std::string>(), unit)) << spec["title"];
    EXPECT_TRUE(std::regex_search(spec["yLabel"].get<std::string>(), unit)) << spec["title"];
  }
}

}  // namespace
}  // namespace frlq
