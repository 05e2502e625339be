#include "report/html_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/input_error.h"
#include "core/result_directory.h"
#include "report/chart_js_script.h"
#include "report/downsampling.h"
#include "report/html_text.h"

namespace frlq::report {

bool HtmlReportOptions::IsValid(std::string* error) const {
  if (max_points_per_series < 4) {
    if (error != nullptr) {
      *error = "HtmlReportOptions.max_points_per_series is " +
               std::to_string(max_points_per_series) +
               "; expected >= 4 (first, last and a min/max pair)";
    }
    return false;
  }
  if (chart_height_px < 100 || chart_height_px > 2000) {
    if (error != nullptr) {
      *error = "HtmlReportOptions.chart_height_px is " + std::to_string(chart_height_px) +
               "; expected 100..2000";
    }
    return false;
  }
  return true;
}

HtmlReport::HtmlReport(std::string title, HtmlReportOptions options)
    : title_(std::move(title)), options_(options) {
  std::string error;
  // IsValid runs before the message is built (argument evaluation order is unspecified).
  const bool valid = options_.IsValid(&error);
  Require(valid, "HtmlReport: " + error);
}

void HtmlReport::AddHeading(int level, std::string text) {
  Require(level >= 1 && level <= 4,
          "HtmlReport::AddHeading: level must be 1..4, got " + std::to_string(level));
  Block block;
  block.kind = Block::Kind::kHeading;
  block.level = level;
  block.text = std::move(text);
  blocks_.push_back(std::move(block));
}

void HtmlReport::AddParagraph(std::string text) {
  Block block;
  block.kind = Block::Kind::kParagraph;
  block.text = std::move(text);
  blocks_.push_back(std::move(block));
}

void HtmlReport::AddTable(Table table) {
  std::string error;
  const bool valid = table.IsValid(&error);
  Require(valid, "HtmlReport::AddTable: " + error);
  Block block;
  block.kind = Block::Kind::kTable;
  block.table = std::move(table);
  blocks_.push_back(std::move(block));
}

void HtmlReport::AddPlot(Plot plot) {
  std::vector<Plot> plots;
  plots.push_back(std::move(plot));
  AddPlotRow(std::move(plots));
}

void HtmlReport::AddPlotRow(std::vector<Plot> plots) {
  Require(!plots.empty(), "HtmlReport::AddPlotRow: no plots given");
  for (const Plot& plot : plots) {
    std::string error;
    const bool valid = plot.IsValid(&error);
    Require(valid, "HtmlReport::AddPlot: " + error);
  }
  plot_count_ += plots.size();
  Block block;
  block.kind = Block::Kind::kPlotRow;
  block.plots = std::move(plots);
  blocks_.push_back(std::move(block));
}

void HtmlReport::AddPreformatted(std::string title, std::string text) {
  Block block;
  block.kind = Block::Kind::kPreformatted;
  block.title = std::move(title);
  block.text = std::move(text);
  blocks_.push_back(std::move(block));
}

void HtmlReport::AddKeyValueList(std::string title,
                                 std::vector<std::pair<std::string, std::string>> items) {
  Block block;
  block.kind = Block::Kind::kKeyValueList;
  block.title = std::move(title);
  block.items = std::move(items);
  blocks_.push_back(std::move(block));
}

void HtmlReport::WriteFile(const std::filesystem::path& path) const {
  WriteFileAtomically(path, Render());
}

namespace {

// Matplotlib's "tab10" palette: distinguishable, and the same order in every plot so that a
// design keeps its colour across the step, command and Bode plots when added in the same order.
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr const char* kDefaultLimitColor = "#8b0000";
constexpr const char* kDefaultBandFill = "rgba(44,160,44,0.15)";
// Opacity of a band fill given as an opaque "#rrggbb" colour: light enough that curves drawn on
// top stay readable.
constexpr double kBandFillAlpha = 0.18;

std::string BandFillColor(const std::string& color) {
  if (color.empty()) return kDefaultBandFill;
  if (color.size() == 7 && color[0] == '#' &&
      std::all_of(color.begin() + 1, color.end(),
                  [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; })) {
    const auto channel = [&](int offset) {
      return std::stoi(color.substr(static_cast<std::size_t>(offset), 2), nullptr, 16);
    };
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "rgba(%d,%d,%d,%.2f)", channel(1), channel(3), channel(5),
                  kBandFillAlpha);
    return buffer;
  }
  return color;  // any other CSS colour is used as given (give rgba() for transparency)
}

// A value that can be drawn on an axis of the given scale: finite, and positive on a log axis.
bool Drawable(double value, AxisScale scale) {
  return std::isfinite(value) && (scale == AxisScale::kLinear || value > 0.0);
}

std::string AxisNumber(double value, AxisScale scale) {
  return Drawable(value, scale) ? FormatRoundTrip(value) : "null";
}

struct Extent {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void Include(double value, AxisScale scale) {
    if (!Drawable(value, scale)) return;
    min = std::min(min, value);
    max = std::max(max, value);
  }
  AxisRange Resolve(const std::optional<AxisRange>& range, AxisScale scale) const {
    if (range) return *range;
    if (min <= max) return {min, max};
    return scale == AxisScale::kLinear ? AxisRange{0.0, 1.0} : AxisRange{1.0, 10.0};
  }
};

std::string JsonArray(const std::vector<double>& values, AxisScale scale) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ',';
    out += AxisNumber(values[i], scale);
  }
  out += ']';
  return out;
}

// Uniform decimation keeping the first and last sample, for band curves (lower and upper must
// keep a common x, so the per-curve min/max selection does not apply; envelopes are smooth).
std::vector<std::size_t> DecimatedIndices(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> indices;
  if (n <= max_points) {
    for (std::size_t i = 0; i < n; ++i) indices.push_back(i);
    return indices;
  }
  for (std::size_t k = 0; k < max_points; ++k) indices.push_back(k * (n - 1) / (max_points - 1));
  return indices;
}

std::string DatasetJson(const std::string& kind, const std::string& label, const std::string& color,
                        const std::vector<double>& x, const std::vector<double>& y,
                        const Plot& plot) {
  return "{\"kind\":" + JsonString(kind) + ",\"label\":" + JsonString(label) +
         ",\"color\":" + JsonString(color) + ",\"x\":" + JsonArray(x, plot.x_scale) +
         ",\"y\":" + JsonArray(y, plot.y_scale) + "}";
}

std::string ChartSpecJson(const Plot& plot, const std::string& canvas_id, std::size_t max_points) {
  Extent x_extent, y_extent;
  for (const Series& s : plot.series) {
    for (double v : s.x) x_extent.Include(v, plot.x_scale);
    for (double v : s.y) y_extent.Include(v, plot.y_scale);
  }
  for (const Band& b : plot.bands) {
    for (double v : b.x) x_extent.Include(v, plot.x_scale);
    for (double v : b.lower) y_extent.Include(v, plot.y_scale);
    for (double v : b.upper) y_extent.Include(v, plot.y_scale);
  }
  for (const HorizontalLine& line : plot.horizontal_lines) y_extent.Include(line.y, plot.y_scale);
  for (const VerticalLine& line : plot.vertical_lines) x_extent.Include(line.x, plot.x_scale);
  const AxisRange x_range = x_extent.Resolve(plot.x_range, plot.x_scale);
  const AxisRange y_range = y_extent.Resolve(plot.y_range, plot.y_scale);

  std::vector<std::string> datasets;
  // Bands first so that curves are drawn on top of the shading.
  for (const Band& band : plot.bands) {
    const std::vector<std::size_t> kept = DecimatedIndices(band.x.size(), max_points);
    std::vector<double> x, lower, upper;
    for (std::size_t i : kept) {
      x.push_back(band.x[i]);
      lower.push_back(band.lower[i]);
      upper.push_back(band.upper[i]);
    }
    const std::string fill = BandFillColor(band.color);
    datasets.push_back(DatasetJson("bandLower", band.label, fill, x, lower, plot));
    datasets.push_back(DatasetJson("bandUpper", band.label, fill, x, upper, plot));
  }
  std::size_t palette_index = 0;
  for (const Series& s : plot.series) {
    const std::string color =
        s.color.empty() ? kPalette[palette_index++ % std::size(kPalette)] : s.color;
    const char* kind = s.style == SeriesStyle::kLine     ? "line"
                       : s.style == SeriesStyle::kDashed ? "dashed"
                                                         : "points";
    const DownsampledCurve curve = DownsampleMinMax(s.x, s.y, max_points);
    datasets.push_back(DatasetJson(kind, s.label, color, curve.x, curve.y, plot));
  }
  for (const HorizontalLine& line : plot.horizontal_lines) {
    datasets.push_back(DatasetJson(line.style == LineStyle::kDashed ? "limitDashed" : "limit",
                                   line.label, line.color.empty() ? kDefaultLimitColor : line.color,
                                   {x_range.min, x_range.max}, {line.y, line.y}, plot));
  }
  for (const VerticalLine& line : plot.vertical_lines) {
    datasets.push_back(DatasetJson(line.style == LineStyle::kDashed ? "limitDashed" : "limit",
                                   line.label, line.color.empty() ? kDefaultLimitColor : line.color,
                                   {line.x, line.x}, {y_range.min, y_range.max}, plot));
  }

  const auto scale_name = [](AxisScale scale) {
    return scale == AxisScale::kLinear ? "\"linear\"" : "\"logarithmic\"";
  };
  const auto range_json = [&](const std::optional<AxisRange>& range, AxisScale scale) {
    if (!range) return std::string("null");
    return "[" + AxisNumber(range->min, scale) + "," + AxisNumber(range->max, scale) + "]";
  };
  std::string out =
      "{\"canvas\":" + JsonString(canvas_id) + ",\"title\":" + JsonString(plot.title) +
      ",\"xLabel\":" + JsonString(plot.x_label) + ",\"yLabel\":" + JsonString(plot.y_label) +
      ",\"xScale\":" + scale_name(plot.x_scale) + ",\"yScale\":" + scale_name(plot.y_scale) +
      ",\"xRange\":" + range_json(plot.x_range, plot.x_scale) +
      ",\"yRange\":" + range_json(plot.y_range, plot.y_scale) + ",\"datasets\":[";
  for (std::size_t i = 0; i < datasets.size(); ++i) {
    if (i > 0) out += ",\n";
    out += datasets[i];
  }
  out += "]}";
  return out;
}

// Chart.js is inlined in a <script> element, which ends at the first "</script" whatever the
// JavaScript context; the Debian 3.9.1 file has none, but escape defensively ("<\/" means "</" in
// JS strings and regular expressions, the only places such text can occur).
std::string InlineSafeScript(const std::string& script) {
  std::string out;
  out.reserve(script.size());
  for (std::size_t i = 0; i < script.size(); ++i) {
    if (script[i] == '<' && i + 1 < script.size() && script[i + 1] == '/' &&
        i + 8 <= script.size()) {
      std::string word = script.substr(i + 2, 6);
      std::transform(word.begin(), word.end(), word.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (word == "script") {
        out += "<\\/";
        ++i;
        continue;
      }
    }
    out += script[i];
  }
  return out;
}

constexpr const char* kStyleSheet = R"css(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       margin: 1.5em auto; max-width: 1240px; padding: 0 1em; color: #222; background: #fff; }
h1 { font-size: 1.6em; border-bottom: 2px solid #444; padding-bottom: .2em; }
h2 { font-size: 1.3em; margin-top: 1.4em; } h3 { font-size: 1.1em; } h4, h5 { font-size: 1em; }
table.report-table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .92em; }
table.report-table caption { text-align: left; font-weight: 600; padding-bottom: .3em; }
table.report-table th, table.report-table td { border: 1px solid #ccc; padding: .25em .6em;
       text-align: left; vertical-align: top; }
table.report-table th { background: #f0f3f7; }
table.report-table td[title] { cursor: help; }
.table-wrap { overflow-x: auto; max-width: 100%; }
.badge { display: inline-block; padding: .05em .55em; border-radius: .7em; font-weight: 600;
         color: #fff; white-space: nowrap; }
.status-pass .badge { background: #2e7d32; } .status-fail .badge { background: #c62828; }
.status-info .badge { background: #1565c0; }
.chart-row { display: flex; gap: 1em; flex-wrap: wrap; margin: .6em 0 1.2em; }
figure.chart { flex: 1 1 0; min-width: 360px; margin: 0; border: 1px solid #e3e3e3;
               padding: .4em; }
.chart-box { position: relative; width: 100%; }
figure.chart figcaption { font-size: .85em; color: #555; margin-top: .3em; }
pre.preformatted { background: #f6f8fa; border: 1px solid #ddd; padding: .7em; overflow-x: auto;
                   font-size: .85em; white-space: pre-wrap; }
dl.key-values { display: grid; grid-template-columns: max-content auto; gap: .2em 1em; }
dl.key-values dt { font-weight: 600; } dl.key-values dd { margin: 0; font-family: monospace; }
#frlq-js-errors { border: 2px solid #c62828; background: #fdecea; color: #8e0000;
                  padding: .5em 1em; margin: 1em 0; }
footer { margin-top: 2em; font-size: .8em; color: #777; }
)css";

// Runs first in <body>: collects JavaScript errors (including those thrown while Chart.js itself
// loads) into the visible error box and console.error.
constexpr const char* kErrorScript = R"js(
(function () {
  var count = 0;
  window.frlqReportError = function (message) {
    count += 1;
    document.body.dataset.chartErrors = String(count);
    console.error('frlq report error: ' + message);
    var box = document.getElementById('frlq-js-errors');
    if (box) {
      box.hidden = false;
      var item = document.createElement('li');
      item.textContent = message;
      box.querySelector('ul').appendChild(item);
    }
  };
  window.addEventListener('error', function (event) {
    window.frlqReportError('JavaScript error: ' + event.message + ' (line ' + event.lineno + ')');
  });
})();
)js";

// Builds Chart.js configurations from the compact specs (x and y arrays per dataset, emitted by
// C++), draws every chart, checks that its canvas is visible, then sets the completion marker.
constexpr const char* kRenderScript = R"js(
(function () {
  var rendered = 0;
  function buildDataset(d) {
    var data = [];
    for (var i = 0; i < d.x.length; ++i) data.push({x: d.x[i], y: d.y[i]});
    var ds = {label: d.label, data: data, borderColor: d.color, backgroundColor: d.color,
              borderWidth: 1.6, pointRadius: 0, pointHitRadius: 4, showLine: true,
              spanGaps: false, fill: false, frlqInLegend: true};
    if (d.kind === 'dashed') ds.borderDash = [7, 4];
    if (d.kind === 'points') { ds.showLine = false; ds.pointRadius = 3; }
    if (d.kind === 'limit' || d.kind === 'limitDashed') {
      ds.borderWidth = 1.3;
      if (d.kind === 'limitDashed') ds.borderDash = [4, 4];
    }
    if (d.kind === 'bandLower' || d.kind === 'bandUpper') {
      ds.borderWidth = 0;
      ds.borderColor = 'rgba(0,0,0,0)';
      ds.pointHitRadius = 0;
    }
    if (d.kind === 'bandLower') ds.frlqInLegend = false;
    if (d.kind === 'bandUpper') ds.fill = '-1';
    return ds;
  }
  function buildScale(type, label, range) {
    var scale = {type: type, title: {display: label !== '', text: label}};
    if (range) { scale.min = range[0]; scale.max = range[1]; }
    if (type === 'logarithmic') {
      // Label 1, 2 and 5 times powers of ten, in plain notation (Chart.js prints "1,000.0").
      scale.ticks = {callback: function (value) {
        var mantissa = value / Math.pow(10, Math.floor(Math.log10(value) + 1e-9));
        var labelled = [1, 2, 5].some(function (m) { return Math.abs(mantissa - m) < 1e-6; });
        return labelled ? String(Number(value.toPrecision(4))) : '';
      }};
    }
    return scale;
  }
  function buildConfig(spec) {
    return {
      type: 'line',
      data: {datasets: spec.datasets.map(buildDataset)},
      options: {
        animation: false,
        responsive: true,
        maintainAspectRatio: false,
        interaction: {mode: 'nearest', intersect: false},
        plugins: {
          title: {display: spec.title !== '', text: spec.title},
          legend: {labels: {
            usePointStyle: true,
            filter: function (item, data) {
              return data.datasets[item.datasetIndex].frlqInLegend !== false;
            },
            // Legend symbols as drawn: a (dashed) line, a dot for point data, a box for bands.
            generateLabels: function (chart) {
              var items = Chart.defaults.plugins.legend.labels.generateLabels(chart);
              items.forEach(function (item) {
                var kind = spec.datasets[item.datasetIndex].kind;
                item.pointStyle = kind === 'points' ? 'circle'
                                : kind === 'bandUpper' ? 'rect' : 'line';
              });
              return items;
            }
          }}
        },
        scales: {x: buildScale(spec.xScale, spec.xLabel, spec.xRange),
                 y: buildScale(spec.yScale, spec.yLabel, spec.yRange)}
      }
    };
  }
  if (typeof Chart === 'undefined') {
    window.frlqReportError('Chart.js is not loaded: none of the ' + frlqChartSpecs.length +
                           ' charts can be drawn');
  } else {
    frlqChartSpecs.forEach(function (spec) {
      try {
        var canvas = document.getElementById(spec.canvas);
        new Chart(canvas, buildConfig(spec));
        if (canvas.offsetWidth > 0 && canvas.offsetHeight > 0) {
          rendered += 1;
        } else {
          window.frlqReportError('chart "' + spec.title + '" has an invisible canvas');
        }
      } catch (error) {
        window.frlqReportError('chart "' + spec.title + '" failed: ' + error);
      }
    });
  }
  document.body.dataset.chartsRendered = String(rendered);
})();
)js";

}  // namespace

std::string HtmlReport::Render() const {
  std::string html;
  html.reserve(ChartJsScript().size() + 4096 + 64 * 1024 * plot_count_);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + EscapeHtml(title_) + "</title>\n<style>" + kStyleSheet + "</style>\n";
  html += "</head>\n<body data-charts-expected=\"" + std::to_string(plot_count_) + "\">\n";
  html +=
      "<div id=\"frlq-js-errors\" hidden><strong>Errors while drawing the charts (the plots "
      "below may be missing or incomplete):</strong><ul></ul></div>\n";
  html += "<script>" + std::string(kErrorScript) + "</script>\n";
  if (plot_count_ > 0) {
    html += "<noscript><div id=\"frlq-noscript\">JavaScript is disabled: the " +
            std::to_string(plot_count_) + " charts of this report cannot be drawn.</div>" +
            "</noscript>\n";
  }
  html += "<h1>" + EscapeHtml(title_) + "</h1>\n";

  std::vector<std::string> specs;
  std::size_t chart_index = 0;
  for (const Block& block : blocks_) {
    switch (block.kind) {
      case Block::Kind::kHeading: {
        const std::string tag = "h" + std::to_string(block.level + 1);
        html += "<" + tag + ">" + EscapeHtml(block.text) + "</" + tag + ">\n";
        break;
      }
      case Block::Kind::kParagraph:
        html += "<p>" + EscapeHtml(block.text) + "</p>\n";
        break;
      case Block::Kind::kTable: {
        const Table& table = block.table;
        // Wide tables (a batch summary, a matrix of many items) scroll inside the page.
        html += "<div class=\"table-wrap\"><table class=\"report-table\">\n";
        if (!table.title.empty()) html += "<caption>" + EscapeHtml(table.title) + "</caption>\n";
        if (!table.headers.empty()) {
          html += "<thead><tr>";
          for (const std::string& header : table.headers) {
            html += "<th>" + EscapeHtml(header) + "</th>";
          }
          html += "</tr></thead>\n";
        }
        html += "<tbody>\n";
        for (const std::vector<TableCell>& row : table.rows) {
          html += "<tr>";
          for (const TableCell& cell : row) {
            const std::string title =
                cell.hover.empty() ? "" : " title=\"" + EscapeHtml(cell.hover) + "\"";
            switch (cell.status) {
              case CellStatus::kNone:
                html += "<td" + title + ">" + EscapeHtml(cell.text) + "</td>";
                break;
              case CellStatus::kPass:
              case CellStatus::kFail:
              case CellStatus::kInfo: {
                const char* name = cell.status == CellStatus::kPass   ? "pass"
                                   : cell.status == CellStatus::kFail ? "fail"
                                                                      : "info";
                html += std::string("<td class=\"status-") + name + "\"" + title +
                        "><span class=\"badge\">" + EscapeHtml(cell.text) + "</span></td>";
                break;
              }
            }
          }
          html += "</tr>\n";
        }
        html += "</tbody>\n</table></div>\n";
        break;
      }
      case Block::Kind::kPlotRow:
        html += "<div class=\"chart-row\">\n";
        for (const Plot& plot : block.plots) {
          const std::string id = "frlq-chart-" + std::to_string(chart_index++);
          html += "<figure class=\"chart\"><div class=\"chart-box\" style=\"height:" +
                  std::to_string(options_.chart_height_px) + "px\"><canvas class=\"frlq-chart\" " +
                  "id=\"" + id + "\" role=\"img\" aria-label=\"" + EscapeHtml(plot.title) +
                  "\"></canvas></div>";
          if (!plot.caption.empty()) {
            html += "<figcaption>" + EscapeHtml(plot.caption) + "</figcaption>";
          }
          html += "</figure>\n";
          specs.push_back(ChartSpecJson(plot, id, options_.max_points_per_series));
        }
        html += "</div>\n";
        break;
      case Block::Kind::kPreformatted:
        html += "<section class=\"preformatted\">";
        if (!block.title.empty()) html += "<h3>" + EscapeHtml(block.title) + "</h3>";
        html += "<pre class=\"preformatted\">" + EscapeHtml(block.text) + "</pre></section>\n";
        break;
      case Block::Kind::kKeyValueList:
        html += "<section class=\"key-values\">";
        if (!block.title.empty()) html += "<h3>" + EscapeHtml(block.title) + "</h3>";
        html += "<dl class=\"key-values\">";
        for (const auto& [key, value] : block.items) {
          html += "<dt>" + EscapeHtml(key) + "</dt><dd>" + EscapeHtml(value) + "</dd>";
        }
        html += "</dl></section>\n";
        break;
    }
  }

  html += "<footer>Self-contained report: charts drawn by the inlined Chart.js " +
          std::string(ChartJsVersion()) +
          " (MIT licence); non-finite values are shown as gaps (emitted as null).</footer>\n";
  if (plot_count_ > 0) {
    if (!options_.omit_chart_script_for_testing) {
      html += "<script>\n" + InlineSafeScript(ChartJsScript()) + "\n</script>\n";
    }
    html += "<script>\nvar frlqChartSpecs = [\n";
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (i > 0) html += ",\n";
      html += specs[i];
    }
    html += "];\n</script>\n<script>" + std::string(kRenderScript) + "</script>\n";
  } else {
    html += "<script>document.body.dataset.chartsRendered = '0';</script>\n";
  }
  html += "</body>\n</html>\n";
  return html;
}

}  // namespace frlq::report
