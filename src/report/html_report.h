// Self-contained HTML report: headings, paragraphs, tables with pass/fail badges, Chart.js plots
// (inlined, no network needed), preformatted provenance blocks and key/value lists, in the order
// they were added. Generic: no frlq-specific types.
//
// Rendering contract (used by the headless-browser test, tests/report/):
//  * every plot is a <canvas class="frlq-chart"> drawn by the inlined Chart.js;
//  * after all charts are drawn the page sets document.body.dataset.chartsRendered to the number
//    of charts drawn (attribute data-charts-rendered) and data-charts-expected to the number of
//    plots;
//  * any JavaScript error (a chart throwing, Chart.js missing, window.onerror) is shown in a
//    visible red box <div id="frlq-js-errors"> and also sent to console.error, and sets
//    document.body.dataset.chartErrors to the error count.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "report/plot.h"
#include "report/table.h"

namespace frlq::report {

struct HtmlReportOptions {
  /// Series and bands longer than this are downsampled (min/max preserving, downsampling.h)
  /// before embedding; >= 4. 2000 points per curve is finer than a ~1000 px wide chart can show
  /// and keeps a page with a dozen plots well below a few MB.
  std::size_t max_points_per_series = 2000;
  /// Canvas height of one chart in CSS pixels (width follows the page); 100..2000.
  int chart_height_px = 360;
  /// Testing only: leave Chart.js out of the page so the browser check can prove that it detects
  /// a page whose charts fail to draw. Reports for users keep the default.
  bool omit_chart_script_for_testing = false;

  bool IsValid(std::string* error) const;
};

class HtmlReport {
 public:
  /// `title` goes into <title> and the top <h1>. Throws ContractError for invalid options.
  explicit HtmlReport(std::string title, HtmlReportOptions options = {});

  /// level 1..4 (rendered h2..h5 since the report title is the h1). Throws ContractError.
  void AddHeading(int level, std::string text);
  void AddParagraph(std::string text);
  /// Throws ContractError when !table.IsValid().
  void AddTable(Table table);
  /// Throws ContractError when !plot.IsValid().
  void AddPlot(Plot plot);
  /// Plots side by side (e.g. Bode magnitude and phase); each checked as in AddPlot.
  void AddPlotRow(std::vector<Plot> plots);
  /// A titled <pre> block (config text, provenance); text is escaped, whitespace kept.
  void AddPreformatted(std::string title, std::string text);
  /// A titled definition list of (key, value) pairs (version, git commit, seeds, date).
  void AddKeyValueList(std::string title, std::vector<std::pair<std::string, std::string>> items);

  /// Number of plots added so far (the value chartsRendered reaches in a browser).
  std::size_t plot_count() const { return plot_count_; }

  /// The complete HTML document.
  std::string Render() const;
  /// Render() written atomically (WriteFileAtomically); throws std::runtime_error naming the
  /// path on failure.
  void WriteFile(const std::filesystem::path& path) const;

 private:
  struct Block {
    enum class Kind { kHeading, kParagraph, kTable, kPlotRow, kPreformatted, kKeyValueList };
    Kind kind = Kind::kParagraph;
    int level = 0;
    std::string title;
    std::string text;
    Table table;
    std::vector<Plot> plots;
    std::vector<std::pair<std::string, std::string>> items;
  };

  std::string title_;
  HtmlReportOptions options_;
  std::vector<Block> blocks_;
  std::size_t plot_count_ = 0;
};

}  // namespace frlq::report
