#include "report/html_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "core/result_directory.h"
#include "report/chart_js_script.h"

namespace frlq::report {
namespace {

std::size_t CountOccurrences(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++count;
  }
  return count;
}

// The page without the inlined Chart.js (whose licence banner names its home page).
std::string WithoutChartJs(std::string html) {
  const std::size_t at = html.find(ChartJsScript());
  if (at != std::string::npos) html.erase(at, ChartJsScript().size());
  return html;
}

Plot LinearPlot() {
  Plot plot;
  plot.title = "step";
  plot.x_label = "time [s]";
  plot.y_label = "position [mm]";
  plot.series.push_back({"design", {0.0, 0.1, 0.2}, {0.0, 1.0, 0.9}, SeriesStyle::kLine, ""});
  plot.bands.push_back(Band::Constant("band", 0.1, 0.2, 0.8, 1.2));
  plot.horizontal_lines.push_back({"limit", 1.05, LineStyle::kDashed, ""});
  plot.vertical_lines.push_back({"settling", 0.15, LineStyle::kSolid, ""});
  return plot;
}

HtmlReport FullReport() {
  HtmlReport report("Report <1>");
  report.AddHeading(1, "Spec");
  report.AddParagraph("a & b");
  Table table;
  table.title = "spec items";
  table.headers = {"item", "status"};
  table.rows = {{"settling", TableCell::Pass()},
                {"overshoot", TableCell::Fail()},
                {"command", TableCell::Info("n/a")},
                {"plain", "text"}};
  report.AddTable(table);
  report.AddPlot(LinearPlot());
  Plot bode;
  bode.title = "bode";
  bode.x_scale = AxisScale::kLogarithmic;
  bode.series.push_back({"measured", {1.0, 10.0}, {0.0, -20.0}, SeriesStyle::kPoints, ""});
  report.AddPlotRow({bode, bode});
  report.AddPreformatted("config", "a: <b>\n  c: 1");
  report.AddKeyValueList("provenance", {{"git commit", "abc"}, {"seeds", "1, 2"}});
  return report;
}

TEST(HtmlReportTest, IsSelfContainedWithoutExternalUrls) {
  const std::string html = FullReport().Render();
  // No attribute or CSS reference to another resource: src=, href=, url(), @import.
  const std::regex external(R"((src|href)\s*=|url\s*\(|@import|<link\b)", std::regex::icase);
  EXPECT_FALSE(std::regex_search(WithoutChartJs(html), external));
  // Chart.js itself loads nothing either (it only calls canvas.toDataURL, which matches "url(").
  EXPECT_FALSE(std::regex_search(ChartJsScript(), std::regex(R"((src|href)\s*=|@import|<link\b)")));
  EXPECT_EQ(CountOccurrences(html, "http://"), 0u);
  // Chart.js's licence comment names https://www.chartjs.org; nothing else may mention https.
  EXPECT_EQ(CountOccurrences(WithoutChartJs(html), "https://"), 0u);
}

TEST(HtmlReportTest, InlinesChartJsExactlyOnce) {
  const std::string html = FullReport().Render();
  EXPECT_EQ(std::string(ChartJsVersion()), "3.9.1");
  EXPECT_GT(ChartJsScript().size(), 100000u);  // the Debian 3.9.1 chart.min.js has 199560 bytes
  EXPECT_EQ(CountOccurrences(html, ChartJsScript()), 1u);
  EXPECT_EQ(CountOccurrences(html, "<script"), CountOccurrences(html, "</script>"));
}

TEST(HtmlReportTest, CanLeaveChartJsOutForTheBrowserSelfTest) {
  HtmlReportOptions options;
  options.omit_chart_script_for_testing = true;
  HtmlReport report("r", options);
  report.AddPlot(LinearPlot());
  EXPECT_EQ(CountOccurrences(report.Render(), ChartJsScript()), 0u);
}

TEST(HtmlReportTest, RendersStatusCellsAsBadgesWithStatusClasses) {
  const std::string html = FullReport().Render();
  EXPECT_NE(html.find("<td class=\"status-pass\"><span class=\"badge\">pass</span></td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"status-fail\"><span class=\"badge\">fail</span></td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"status-info\"><span class=\"badge\">n/a</span></td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>text</td>"), std::string::npos);
  EXPECT_NE(html.find("<caption>spec items</caption>"), std::string::npos);
}

TEST(HtmlReportTest, GivesCellsWithHoverTextAnEscapedTitle) {
  HtmlReport report("r");
  Table table;
  table.headers = {"verdict", "value"};
  table.rows = {{TableCell::Pass("pass 0.45 s").WithHover("limit <= 0.5 s; margin \"+0.05\""),
                 TableCell("3 V").WithHover("a < b")}};
  report.AddTable(table);
  const std::string html = report.Render();
  EXPECT_NE(html.find("<td class=\"status-pass\" title=\"limit &lt;= 0.5 s; margin "
                      "&quot;+0.05&quot;\"><span class=\"badge\">pass 0.45 s</span></td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td title=\"a &lt; b\">3 V</td>"), std::string::npos);
}

TEST(HtmlReportTest, EscapesAllUserText) {
  const std::string html = FullReport().Render();
  EXPECT_NE(html.find("<title>Report &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<p>a &amp; b</p>"), std::string::npos);
  EXPECT_NE(html.find("<pre class=\"preformatted\">a: &lt;b&gt;\n  c: 1</pre>"), std::string::npos);
  EXPECT_NE(html.find("<dt>git commit</dt><dd>abc</dd>"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
}

TEST(HtmlReportTest, EmitsOneCanvasPerPlotAndTheExpectedCount) {
  const HtmlReport report = FullReport();
  const std::string html = report.Render();
  EXPECT_EQ(report.plot_count(), 3u);
  EXPECT_EQ(CountOccurrences(html, "<canvas class=\"frlq-chart\""), 3u);
  EXPECT_NE(html.find("data-charts-expected=\"3\""), std::string::npos);
  EXPECT_NE(html.find("document.body.dataset.chartsRendered"), std::string::npos);
  EXPECT_NE(html.find("<div id=\"frlq-js-errors\" hidden>"), std::string::npos);
  EXPECT_NE(html.find("<h2>Spec</h2>"), std::string::npos);
}

TEST(HtmlReportTest, WritesNanAsNullAndNonPositiveLogValuesAsNull) {
  HtmlReport report("r");
  Plot plot;
  plot.title = "log";
  plot.x_scale = AxisScale::kLogarithmic;
  const double nan = std::nan("");
  plot.series.push_back({"s<1>", {0.0, 1.0, 10.0}, {nan, 2.5, INFINITY}, SeriesStyle::kLine, ""});
  report.AddPlot(plot);
  const std::string html = report.Render();
  EXPECT_NE(html.find("\"label\":\"s\\u003c1\\u003e\""), std::string::npos);
  EXPECT_NE(html.find("\"x\":[null,1,10],\"y\":[null,2.5,null]"), std::string::npos);
  const std::string specs = html.substr(html.find("var frlqChartSpecs"));
  EXPECT_EQ(specs.find("NaN"), std::string::npos);
  EXPECT_EQ(specs.find("Infinity"), std::string::npos);
}

TEST(HtmlReportTest, DrawsLimitLinesAcrossTheDataExtent) {
  HtmlReport report("r");
  report.AddPlot(LinearPlot());
  const std::string html = report.Render();
  // Horizontal line y = 1.05 over x in [0, 0.2]; vertical line x = 0.15 over y in [0, 1.2].
  EXPECT_NE(html.find("\"label\":\"limit\",\"color\":\"#8b0000\",\"x\":[0,0.2],\"y\":[1.05,1.05]"),
            std::string::npos);
  EXPECT_NE(html.find("\"label\":\"settling\",\"color\":\"#8b0000\",\"x\":[0.15,0.15],"
                      "\"y\":[0,1.2]"),
            std::string::npos);
  EXPECT_NE(html.find("\"kind\":\"bandUpper\""), std::string::npos);
}

TEST(HtmlReportTest, DownsamplesLongSeries) {
  HtmlReportOptions options;
  options.max_points_per_series = 500;
  HtmlReport report("r", options);
  Plot plot;
  Series big{"big", {}, {}, SeriesStyle::kLine, "#000000"};
  for (int i = 0; i < 20000; ++i) {
    big.x.push_back(i);
    big.y.push_back(i == 12345 ? 1e6 : std::sin(0.01 * i));
  }
  plot.series.push_back(big);
  report.AddPlot(plot);
  const std::string html = report.Render();
  const std::size_t begin = html.find("\"label\":\"big\"");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t x_begin = html.find("\"x\":[", begin), x_end = html.find(']', x_begin);
  const std::size_t points = CountOccurrences(html.substr(x_begin, x_end - x_begin), ",") + 1;
  EXPECT_LE(points, 500u);
  EXPECT_GE(points, 496u);
  EXPECT_NE(html.find(",12345,", x_begin), std::string::npos);  // the spike's x survives
  EXPECT_NE(html.find(",1e+06,", x_end), std::string::npos);    // and its y (shortest form)
}

TEST(HtmlReportTest, RejectsInvalidContent) {
  HtmlReport report("r");
  Plot plot;
  plot.title = "p";
  plot.series.push_back({"bad series", {1.0, 2.0}, {1.0}, SeriesStyle::kLine, ""});
  try {
    report.AddPlot(plot);
    FAIL() << "expected ContractError";
  } catch (const ContractError& error) {
    EXPECT_NE(std::string(error.what()).find("bad series"), std::string::npos) << error.what();
  }
  Table table;
  table.headers = {"a", "b"};
  table.rows = {{"only one"}};
  EXPECT_THROW(report.AddTable(table), ContractError);
  EXPECT_THROW(report.AddHeading(0, "x"), ContractError);
  EXPECT_THROW(report.AddPlotRow({}), ContractError);
  EXPECT_EQ(report.plot_count(), 0u);
}

TEST(PlotTest, IsValidChecksRangesOnLogAxes) {
  Plot plot;
  std::string error;
  EXPECT_TRUE(plot.IsValid(&error));
  plot.x_scale = AxisScale::kLogarithmic;
  plot.x_range = AxisRange{0.0, 10.0};
  EXPECT_FALSE(plot.IsValid(&error));
  EXPECT_NE(error.find("logarithmic"), std::string::npos) << error;
  plot.x_range = AxisRange{5.0, 5.0};
  EXPECT_FALSE(plot.IsValid(&error));
  plot.x_range = AxisRange{0.1, 10.0};
  EXPECT_TRUE(plot.IsValid(&error));
  plot.horizontal_lines.push_back({"nan", std::nan(""), LineStyle::kSolid, ""});
  EXPECT_FALSE(plot.IsValid(&error));
}

TEST(HtmlReportOptionsTest, IsValidNamesTheField) {
  HtmlReportOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.max_points_per_series = 3;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_points_per_series"), std::string::npos);
  EXPECT_THROW(HtmlReport("r", options), ContractError);
  options = {};
  options.chart_height_px = 50;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("chart_height_px"), std::string::npos);
}

TEST(HtmlReportTest, WriteFileWritesTheRenderedPage) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "frlq_report_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const HtmlReport report = FullReport();
  report.WriteFile(dir / "report.html");
  EXPECT_EQ(ReadWholeFile(dir / "report.html"), report.Render());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace frlq::report
