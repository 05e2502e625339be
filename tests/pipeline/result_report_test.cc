#include "pipeline/result_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>

#include "core/input_error.h"
#include "core/result_directory.h"
#include "model/spec.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The chart specs the page embeds (var frlqChartSpecs = [...]; see report/html_report.cc).
json ChartSpecs(const std::string& html) {
  const std::string start = "var frlqChartSpecs = ";
  const std::size_t begin = html.find(start);
  const std::size_t end = html.find("];\n</script>", begin);
  if (begin == std::string::npos || end == std::string::npos) return json::array();
  return json::parse(html.substr(begin + start.size(), end + 1 - begin - start.size()));
}

const json* ChartTitled(const json& specs, const std::string& prefix) {
  for (const json& spec : specs) {
    if (spec["title"].get<std::string>().rfind(prefix, 0) == 0) return &spec;
  }
  return nullptr;
}

// The verdict classes of the rows of the first table after `marker` (one vector per row; "" for
// a cell without status).
std::vector<std::vector<std::string>> TableStatuses(const std::string& html,
                                                    const std::string& marker) {
  const std::size_t at = html.find(marker);
  const std::size_t begin = html.rfind("<table", at);
  const std::size_t end = html.find("</table>", at);
  const std::string table = html.substr(begin, end - begin);
  std::vector<std::vector<std::string>> rows;
  const std::regex row_regex("<tr>(.*?)</tr>");
  const std::regex cell_regex("<td( class=\"status-(pass|fail|info)\")?[^>]*>");
  for (auto it = std::sregex_iterator(table.begin(), table.end(), row_regex);
       it != std::sregex_iterator(); ++it) {
    const std::string row = (*it)[1].str();
    if (row.find("<td") == std::string::npos) continue;
    std::vector<std::string> cells;
    for (auto c = std::sregex_iterator(row.begin(), row.end(), cell_regex);
         c != std::sregex_iterator(); ++c) {
      cells.push_back((*c)[2].str());
    }
    rows.push_back(cells);
  }
  return rows;
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

json Evaluation(std::mt19937_64& rng, const std::string& model) {
  std::bernoulli_distribution coin(0.6);
  json check = {{"settled_in_time", coin(rng)}, {"overshoot_ok", coin(rng)},
                {"steady_state_ok", coin(rng)}, {"command_limit_ok", coin(rng)},
                {"phase_margin_ok", coin(rng)}, {"gain_margin_ok", coin(rng)}};
  bool met = true;
  for (const auto& [key, value] : check.items()) met = met && value.get<bool>();
  check["met"] = met;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return {{"schema", "frlq.design_evaluation"},
          {"status", met ? "spec_met" : "spec_not_met"},
          {"spec_met", met},
          {"message", met ? "spec met" : "spec not met"},
          {"model", model},
          {"gain_K", {2.5, 0.08, -150.0}},
          {"step",
           {{"settling_time_absolute_s", 0.3 + 0.4 * u(rng)},
            {"overshoot_fraction", 0.1 * u(rng)},
            {"steady_state_error_m", 1e-4 * u(rng)},
            {"peak_command_v", 12.0 * u(rng)}}},
          {"spec_check", check},
          {"margins",
           {{"phase_margin_deg", 20.0 + 60.0 * u(rng)},
            {"gain_margin_db", nullptr},
            {"disk_margin", 1.2},
            {"disk_phase_deg", 60.0}}},
          {"disturbance", {{"feedback_response_counts", 500.0}, {"feedback_response_m", 0.014}}}};
}

class ResultReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("frlq_result_report_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A tune result with `models` evaluations of random verdicts and a nonlinear verification.
  fs::path TuneFolder(const std::string& name, std::mt19937_64& rng, int models) {
    const fs::path dir = root_ / name;
    EnsureResultMarker(dir);
    json evaluations = json::array(), nonlinear_models = json::array();
    for (int m = 0; m < models; ++m) {
      const std::string model = "offset_m=" + std::to_string(m);
      evaluations.push_back(Evaluation(rng, model));
      const bool met = m % 2 == 0;
      nonlinear_models.push_back(
          {{"model", model},
           {"spec_met", met},
           {"status", met ? "spec_met" : "spec_not_met"},
           {"message", "nonlinear"},
           {"saturated_samples", 10 * m},
           {"settings", {{"command_limit", 10.0}, {"coulomb_friction_n", 20.0}}},
           {"step", {{"settling_time_absolute_s", 0.49}, {"overshoot_fraction", 0.03}}},
           {"anti_windup_comparison",
            {{"none", {{"overshoot_fraction", 0.039}}},
             {"clamping", {{"overshoot_fraction", 0.03}}},
             {"back_calculation", {{"overshoot_fraction", 0.031}}}}}});
    }
    const json result = {
        {"schema", "frlq.tuning_result"},
        {"status", "spec_met"},
        {"controller", "frlq"},
        {"problem", "problems/iibm_axis1"},
        {"design", {{"alpha_s", 0.0059}, {"beta_s", 0.078}, {"beta_over_alpha", 13.2},
                    {"q", 882.5}, {"r", 1.0}, {"integral_weight", 0.0}}},
        {"evaluations", evaluations},
        {"nonlinear_verification",
         {{"status", "spec_not_met"}, {"anti_windup", "clamping"}, {"models", nonlinear_models}}},
        {"provenance", {{"git_commit", "abc123"}, {"date_utc", "2026-12-17T00:00:00Z"}}}};
    WriteText(dir / "result.json", result.dump(2));
    return dir;
  }

  fs::path IdentifyFolder() {
    const fs::path dir = root_ / "identify";
    EnsureResultMarker(dir);
    const json fit = {
        {"schema", "frlq.identification_result"},
        {"status", "ok"},
        {"converged", true},
        {"quality", {{"rms_magnitude_error_db", 0.01}, {"rms_phase_error_deg", 0.1}}},
        {"parameters",
         {{{"name", "gain"}, {"value", 16.8}, {"sd", 0.00047}, {"relative_sd", 2.8e-5},
           {"identifiable", true}, {"at_bound", false}},
          {{"name", "stiffness"}, {"value", 1.5e7}, {"sd", nullptr}, {"relative_sd", nullptr},
           {"identifiable", false}, {"at_bound", true}}}},
        {"identifiability",
         {{{"combination", "gain^1 * b^-0.32"}, {"determined", true}, {"sd", 5.9e-6},
           {"description", "determined"}},
          {{"combination", "stiffness^1"}, {"determined", false}, {"sd", 0.1},
           {"description", "not determined by the data"}}}},
        {"determined_combinations", {"gain^1 * b^-0.32"}}};
    WriteText(dir / "fit.json", fit.dump(2));
    std::string csv =
        "frequency_hz,omega_rad_s,data_magnitude_db,data_phase_deg,model_magnitude_db,"
        "model_phase_deg,magnitude_error_db,phase_error_deg,weight\n";
    for (int i = 0; i < 5; ++i) {
      const double f = 0.1 * (i + 1);
      // A wrapped data phase (150, 160, 170, -160, -150) that the plot must draw unwrapped
      // (..., 170, 200, 210).
      const double phase = i < 3 ? 150.0 + 10.0 * i : -190.0 + 10.0 * i;
      csv += std::to_string(f) + ",0," + std::to_string(-5.0 * i) + "," + std::to_string(phase) +
             "," + std::to_string(-5.0 * i + 0.001 * i) + "," + std::to_string(phase) + "," +
             std::to_string(0.001 * i) + "," + std::to_string(-0.002 * i) + ",1\n";
    }
    WriteText(dir / "residuals.csv", csv);
    return dir;
  }

  fs::path EvaluateFolder() {
    const fs::path dir = root_ / "evaluate";
    EnsureResultMarker(dir);
    std::mt19937_64 rng(7);
    const json result = {
        {"schema", "frlq.evaluation_result"},
        {"status", "completed"},
        {"problem", "problems/iibm_axis1"},
        {"models",
         {{"truth",
           {{"designs",
             {{"paper", {{"kind", "frlq"},
                         {"values", {{"alpha_s", 0.02}, {"beta_s", 0.2}, {"r", 1.0}, {"q", 1000.0}}},
                         {"evaluation", Evaluation(rng, "truth")}}},
              {"pd", {{"kind", "pd"},
                      {"values", {{"kp_per_m", 262.4}, {"kd_per_m_s", 18.7}}},
                      {"evaluation", Evaluation(rng, "truth")}}}}}}}}}};
    WriteText(dir / "result.json", result.dump(2));
    std::string csv = "time_s,truth_paper_position_m,truth_paper_command_v,truth_pd_position_m\n";
    for (int i = 0; i <= 100; ++i) {
      const double t = 0.01 * i;
      csv += std::to_string(t) + "," + std::to_string(0.5588 * (1.0 - std::exp(-8.0 * t))) +
             ",1," + std::to_string(0.5588 * (1.0 - std::exp(-12.0 * t))) + "\n";
    }
    WriteText(dir / "step_responses.csv", csv);
    return dir;
  }

  fs::path root_;
};

// Property over 20 seeded draws of random verdict patterns: one matrix row per evaluation, one
// cell per item, each badge the verdict result.json states (never recomputed from the values).
TEST_F(ResultReportTest, TuneMatrixCellsStateTheResultsVerdicts) {
  std::mt19937_64 rng(20261217);
  for (int draw = 0; draw < 20; ++draw) {
    const int models = 1 + draw % 4;
    const fs::path dir = TuneFolder("tune_" + std::to_string(draw), rng, models);
    const ResultFolder folder = ReadResultFolder(dir);
    ASSERT_EQ(folder.kind, ResultFolderKind::kTune);
    const std::string html = BuildResultReport({folder}, "t").Render();
    const auto rows = TableStatuses(html, "Spec compliance of the tuned design");
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(models)) << "draw " << draw;
    const char* flags[] = {"settled_in_time", "overshoot_ok",    "steady_state_ok",
                           "command_limit_ok", "phase_margin_ok", "gain_margin_ok"};
    for (int m = 0; m < models; ++m) {
      const json& e = folder.result["evaluations"][m];
      ASSERT_EQ(rows[m].size(), 10u);
      EXPECT_EQ(rows[m][1], e["spec_met"].get<bool>() ? "pass" : "fail");
      for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(rows[m][2 + i], e["spec_check"][flags[i]].get<bool>() ? "pass" : "fail")
            << "draw " << draw << " model " << m << " " << flags[i];
      }
    }
    // The nonlinear verification: one row per model with its verdict.
    const auto nonlinear = TableStatuses(html, "Step on the nonlinear plant");
    ASSERT_EQ(nonlinear.size(), static_cast<std::size_t>(models));
    for (int m = 0; m < models; ++m) EXPECT_EQ(nonlinear[m][1], m % 2 == 0 ? "pass" : "fail");
    EXPECT_NE(html.find("3.9 / 3 / 3.1"), std::string::npos);  // anti-windup overshoot [%]
    EXPECT_NE(html.find("<td>α (alpha)</td><td>0.0059</td><td>s</td>"), std::string::npos);
    EXPECT_NE(html.find("<td>q</td><td>882.5</td><td>1/m²</td>"), std::string::npos);
    EXPECT_NE(html.find("[2.5, 0.08, -150]"), std::string::npos);  // the gains
    const json specs = ChartSpecs(html);
    EXPECT_NE(ChartTitled(specs, "Input weight |W"), nullptr);
  }
}

// The global verification (issue 10 item 5): the verdict as result.json states it, a
// sample_better verdict stated as a finding, the landscape chart from landscape.csv with the
// optimizer's design marked; without the CSV the page says so.
TEST_F(ResultReportTest, TuneVerificationShowsTheVerdictAndTheLandscape) {
  std::mt19937_64 rng(5);
  for (const std::string verdict : {"optimizer_best", "sample_better"}) {
    const fs::path dir = TuneFolder("tune_verified_" + verdict, rng, 2);
    json result = json::parse(ReadWholeFile(dir / "result.json"));
    result["verification"] = {
        {"samples", 256}, {"seed", 1}, {"feasible_samples", 12}, {"non_finite_samples", 3},
        {"constraint_tolerance", 1e-6}, {"objective_tolerance", 1e-3},
        {"objective_unit", "m"}, {"optimizer_objective_value", 0.0127},
        {"optimizer_design", {{"alpha_s", 0.004}, {"q", 740.0}, {"beta_over_alpha", 23.0}}},
        {"best_sample_objective_value", verdict == "sample_better" ? 0.0120 : 0.0130},
        {"best_sample_design", {{"alpha_s", 0.005}, {"q", 700.0}, {"beta_over_alpha", 20.0}}},
        {"relative_gap", verdict == "sample_better" ? 0.055 : -0.024},
        {"verdict", verdict},
        {"landscape",
         {{"file", "landscape.csv"}, {"variables", {"alpha_s", "q"}}, {"scales", {"log", "log"}},
          {"points_per_axis", 3}}}};
    WriteText(dir / "result.json", result.dump(2));
    std::string csv = "alpha_s,q,objective_relative,objective_value,max_constraint_violation,"
                      "feasible\n";
    for (double a : {0.001, 0.01, 0.1}) {
      for (double q : {10.0, 1000.0, 100000.0}) {
        const bool feasible = a == 0.01;
        csv += std::to_string(a) + "," + std::to_string(q) + ",1.5," +
               std::to_string(0.0127 * (1.0 + q / 1e5)) + "," + (feasible ? "0" : "0.3") + "," +
               (feasible ? "1" : "0") + "\n";
      }
    }
    WriteText(dir / "landscape.csv", csv);
    const std::string html = BuildResultReport({ReadResultFolder(dir)}, "t").Render();
    EXPECT_NE(html.find("Global verification"), std::string::npos);
    EXPECT_NE(html.find(verdict), std::string::npos);
    EXPECT_EQ(html.find("Finding: a feasible sampled design is better") != std::string::npos,
              verdict == "sample_better");
    const json specs = ChartSpecs(html);
    const json* chart = ChartTitled(specs, "Objective landscape over alpha_s and q");
    ASSERT_NE(chart, nullptr) << html.substr(0, 2000);
    EXPECT_EQ((*chart)["xScale"], "logarithmic");
    EXPECT_EQ((*chart)["yScale"], "logarithmic");
    // 9 grid points in the bins and the infeasible series, plus the two markers.
    int points = 0;
    bool optimum_marked = false;
    for (const json& d : (*chart)["datasets"]) {
      if (d["kind"] != "points") continue;
      points += static_cast<int>(d["x"].size());
      if (d["label"] == "optimizer's design") {
        optimum_marked = d["x"][0] == 0.004 && d["y"][0] == 740.0;
      }
    }
    EXPECT_EQ(points, 9 + 2);
    EXPECT_TRUE(optimum_marked) << chart->dump();
    // Without the CSV: said, no chart.
    fs::remove(dir / "landscape.csv");
    const std::string bare = BuildResultReport({ReadResultFolder(dir)}, "t").Render();
    EXPECT_NE(bare.find("No landscape.csv"), std::string::npos);
    EXPECT_EQ(ChartTitled(ChartSpecs(bare), "Objective landscape"), nullptr);
  }
}

TEST_F(ResultReportTest, IdentifySectionsShowParametersIdentifiabilityAndResiduals) {
  const ResultFolder folder = ReadResultFolder(IdentifyFolder());
  ASSERT_EQ(folder.kind, ResultFolderKind::kIdentify);
  const std::string html = BuildResultReport({folder}, "t").Render();
  EXPECT_NE(html.find("<td>gain</td><td>16.8</td><td>0.00047</td><td>0.0028 %</td>"),
            std::string::npos);
  const auto parameters = TableStatuses(html, "Identified parameters");
  ASSERT_EQ(parameters.size(), 2u);
  EXPECT_EQ(parameters[0][4], "pass");  // identifiable
  EXPECT_EQ(parameters[1][4], "fail");
  EXPECT_EQ(parameters[1][5], "fail");  // at bound
  const auto directions = TableStatuses(html, "Identifiability: each direction");
  ASSERT_EQ(directions.size(), 2u);
  EXPECT_EQ(directions[0][1], "pass");
  EXPECT_EQ(directions[1][1], "fail");
  EXPECT_NE(html.find("the parameters alone are not identifiable: gain^1 * b^-0.32."),
            std::string::npos);
  const json specs = ChartSpecs(html);
  const json* residual = ChartTitled(specs, "Fit residual: phase");
  ASSERT_NE(residual, nullptr);
  EXPECT_EQ((*residual)["xLabel"], "frequency [Hz]");
  EXPECT_EQ((*residual)["yLabel"], "phase error [deg]");
  const json& y = (*residual)["datasets"][0]["y"];
  ASSERT_EQ(y.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(y[i].get<double>(), -0.002 * i, 1e-12);
  const json* phase = ChartTitled(specs, "Data and fitted model: phase");
  ASSERT_NE(phase, nullptr);
  const json& data = (*phase)["datasets"][1]["y"];
  EXPECT_NEAR(data[3].get<double>(), 200.0, 1e-9);  // -160 unwrapped after 170
  EXPECT_NEAR(data[4].get<double>(), 210.0, 1e-9);
}

TEST_F(ResultReportTest, EvaluateErrorPlotBandIsTheSpecBand) {
  const ResultFolder folder = ReadResultFolder(EvaluateFolder());
  ASSERT_EQ(folder.kind, ResultFolderKind::kEvaluate);
  const Spec spec = LoadSpec("problems/iibm_axis1/spec.yaml");
  const std::string html = BuildResultReport({folder}, "t").Render();
  const json specs = ChartSpecs(html);
  const json* error = ChartTitled(specs, "Tracking error on truth");
  ASSERT_NE(error, nullptr);
  int sides = 0;
  for (const json& d : (*error)["datasets"]) {
    if (d["kind"] == "bandLower" || d["kind"] == "bandUpper") {
      ++sides;
      EXPECT_DOUBLE_EQ(d["x"][0].get<double>(), spec.settling_time_s);
      EXPECT_DOUBLE_EQ(d["y"][0].get<double>(),
                       (d["kind"] == "bandLower" ? -1e3 : 1e3) * spec.settling_band_m);
    }
    if (d["kind"] == "line" && d["label"] == "pd") {
      // error = position - target, in mm: -558.8 mm at t = 0.
      EXPECT_NEAR(d["y"][0].get<double>(), -1e3 * spec.travel_m, 1e-9);
    }
  }
  EXPECT_EQ(sides, 2);
  EXPECT_EQ(TableStatuses(html, "Spec compliance of every design").size(), 2u);
  EXPECT_NE(html.find("<td>Kp</td><td>262.4</td><td>V/m</td>"), std::string::npos);
}

TEST_F(ResultReportTest, RefusesWhatIsNotAReportableResult) {
  const auto expect_refused = [](const fs::path& path, const std::string& expected) {
    try {
      (void)ReadResultFolder(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  expect_refused(root_ / "missing", "does not exist");
  WriteText(root_ / "configs" / "a.yaml", "a: 1\n");
  expect_refused(root_ / "configs", "result folders");
  expect_refused(root_ / "configs" / "a.yaml", "not a folder");
  EnsureResultMarker(root_ / "frf");
  WriteText(root_ / "frf" / "frf.json", "{}");
  expect_refused(root_ / "frf", "frf, excite and export results");
  EnsureResultMarker(root_ / "broken");
  WriteText(root_ / "broken" / "result.json", "{\"schema\": ");
  expect_refused(root_ / "broken", "valid JSON");
  EnsureResultMarker(root_ / "old");
  WriteText(root_ / "old" / "result.json", R"({"schema": "frlq.tuning_result"})");
  try {
    (void)BuildResultReport({ReadResultFolder(root_ / "old")}, "t");
    ADD_FAILURE() << "a result without evaluations was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("result.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("evaluations"), std::string::npos) << e.what();
  }
}

TEST_F(ResultReportTest, WritesAtomicallyAndNeverReplacesAnInputOrAnotherResult) {
  std::mt19937_64 rng(3);
  const fs::path tune = TuneFolder("tune", rng, 2);
  const fs::path identify = IdentifyFolder();
  ResultReportRequest request;
  request.folders = {identify.string(), tune.string()};
  EXPECT_EQ(request.output(), identify.string() + "_report");
  request.output_directory = (root_ / "report").string();
  const std::string path = WriteResultReport(request, "test");
  EXPECT_EQ(path, (root_ / "report" / "report.html").string());
  const json record = json::parse(ReadWholeFile(root_ / "report" / "report.json"));
  EXPECT_EQ(record["schema"], "frlq.report");
  ASSERT_EQ(record["sources"].size(), 2u);
  EXPECT_EQ(record["sources"][0]["kind"], "identify");
  EXPECT_EQ(record["sources"][1]["kind"], "tune");
  EXPECT_TRUE(fs::exists(root_ / "report" / kResultMarkerName));
  // A previous report is replaced; a failing run leaves it as it was.
  WriteResultReport(request, "test");
  const std::string before = ReadWholeFile(root_ / "report" / "report.html");
  ResultReportRequest bad = request;
  bad.folders.push_back((root_ / "missing").string());
  EXPECT_THROW(WriteResultReport(bad, "test"), InputError);
  EXPECT_EQ(ReadWholeFile(root_ / "report" / "report.html"), before);
  // Never an input, another command's result, or a folder that is not frlq's.
  const std::string tune_result = ReadWholeFile(tune / "result.json");
  for (const fs::path& output : {tune, identify}) {
    ResultReportRequest into = request;
    into.output_directory = output.string();
    EXPECT_THROW(WriteResultReport(into, "test"), InputError) << output;
  }
  ResultReportRequest other = request;
  other.folders = {identify.string()};
  other.output_directory = tune.string();
  try {
    WriteResultReport(other, "test");
    ADD_FAILURE() << "replaced a tune result";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another command's result"), std::string::npos);
  }
  EXPECT_EQ(ReadWholeFile(tune / "result.json"), tune_result);
  WriteText(root_ / "plain" / "notes.txt", "mine");
  ResultReportRequest plain = request;
  plain.output_directory = (root_ / "plain").string();
  EXPECT_THROW(WriteResultReport(plain, "test"), InputError);
  EXPECT_EQ(ReadWholeFile(root_ / "plain" / "notes.txt"), "mine");
  ResultReportRequest twice = request;
  twice.folders = {tune.string(), tune.string() + "/"};
  EXPECT_THROW(WriteResultReport(twice, "test"), InputError);
}

}  // namespace
}  // namespace frlq
