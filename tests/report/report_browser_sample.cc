// Writes the sample pages for the headless-browser check (scripts/check_report_in_browser.py):
//   good.html            every report element; the checker must accept it;
//   no_chart_js.html     Chart.js left out (HtmlReportOptions::omit_chart_script_for_testing);
//   chart_throws.html    Chart replaced by a constructor that throws;
//   uncaught_error.html  charts draw, then an uncaught JavaScript error;
//   blank_page.html      charts draw but the page is invisible (CSS), so the screenshot is blank;
//   one_series.html      one chart with one series (a single-design report has no second
//                        palette colour); the checker must accept it;
// the checker must reject each of the broken pages (proves it detects those failures).
// Usage: frlq_report_browser_sample <output directory>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "core/result_directory.h"
#include "report/html_report.h"
#include "report/html_text.h"

namespace {

using namespace frlq::report;  // NOLINT: test program

// Second-order step response y(t) = 1 - exp(-zeta wn t) (cos(wd t) + zeta wn / wd sin(wd t)).
std::vector<double> StepResponse(const std::vector<double>& t, double zeta, double wn,
                                 double final_value) {
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  std::vector<double> y;
  for (double ti : t) {
    y.push_back(final_value * (1.0 - std::exp(-zeta * wn * ti) *
                                         (std::cos(wd * ti) + zeta * wn / wd * std::sin(wd * ti))));
  }
  return y;
}

struct Bode {
  std::vector<double> magnitude_db, phase_deg;
};

// Second-order low-pass wn^2 / (s^2 + 2 zeta wn s + wn^2) at s = j 2 pi f.
Bode SecondOrderBode(const std::vector<double>& frequency_hz, double zeta, double wn) {
  Bode bode;
  for (double f : frequency_hz) {
    const double w = 2.0 * std::numbers::pi * f;
    const double re = wn * wn - w * w, im = 2.0 * zeta * wn * w;
    bode.magnitude_db.push_back(20.0 * std::log10(wn * wn / std::hypot(re, im)));
    bode.phase_deg.push_back(-std::atan2(im, re) * 180.0 / std::numbers::pi);
  }
  return bode;
}

HtmlReport BuildSampleReport(const HtmlReportOptions& options) {
  HtmlReport report("Sample spec-compliance report <checker & self-test>", options);
  report.AddParagraph("Sample page with every report element, for the headless-browser check.");

  Table table;
  table.title = "Specification";
  table.headers = {"item", "limit", "value", "margin", "status"};
  table.rows = {{"settling time [s]", "<= 0.30", "0.251", "0.049", TableCell::Pass()},
                {"overshoot [%]", "<= 5", "6.2", "-1.2", TableCell::Fail()},
                {"peak command [V]", "<= 10", "7.9", "2.1", TableCell::Info("not binding")}};
  report.AddTable(table);

  // Step response with the settling envelope: 6000 samples, so downsampling is exercised.
  std::vector<double> t;
  for (int k = 0; k < 6000; ++k) t.push_back(k * 1e-4);
  const double target_mm = 100.0, band_mm = 3.175, settling_s = 0.3;
  Plot step;
  step.title = "Step response against the spec envelope";
  step.x_label = "time [s]";
  step.y_label = "carriage position [mm]";
  step.series.push_back(
      {"paper design", t, StepResponse(t, 0.5, 30.0, target_mm), SeriesStyle::kDashed, ""});
  step.series.push_back(
      {"tuned FRLQ", t, StepResponse(t, 0.7, 40.0, target_mm), SeriesStyle::kLine, ""});
  Series pd{"tuned PD (with a NaN gap)", t, StepResponse(t, 0.9, 25.0, target_mm),
            SeriesStyle::kLine, ""};
  for (int k = 2000; k < 2100; ++k) pd.y[static_cast<std::size_t>(k)] = std::nan("");
  step.series.push_back(pd);
  step.bands.push_back(Band::Constant("settling band +-3.175 mm", settling_s, t.back(),
                                      target_mm - band_mm, target_mm + band_mm));
  step.horizontal_lines.push_back(
      {"overshoot limit 5 %", 1.05 * target_mm, LineStyle::kDashed, ""});
  step.vertical_lines.push_back({"settling-time limit", settling_s, LineStyle::kSolid, ""});
  step.caption = "Shaded: allowed region after the settling time.";
  report.AddPlot(step);

  // Bode magnitude and phase side by side, log frequency axis, model lines and measured points.
  std::vector<double> f;
  for (int k = 0; k <= 400; ++k) f.push_back(std::pow(10.0, -1.0 + 4.0 * k / 400.0));
  std::vector<double> f_measured;
  for (int k = 0; k <= 30; ++k) f_measured.push_back(std::pow(10.0, -0.5 + 3.0 * k / 30.0));
  const Bode model_a = SecondOrderBode(f, 0.05, 2.0 * std::numbers::pi * 20.0);
  const Bode model_b = SecondOrderBode(f, 0.1, 2.0 * std::numbers::pi * 22.0);
  const Bode measured = SecondOrderBode(f_measured, 0.07, 2.0 * std::numbers::pi * 21.0);
  Plot magnitude, phase;
  magnitude.title = "Plant frequency response: magnitude";
  magnitude.x_label = "frequency [Hz]";
  magnitude.y_label = "magnitude [dB]";
  magnitude.x_scale = AxisScale::kLogarithmic;
  phase = magnitude;
  phase.title = "Plant frequency response: phase";
  phase.y_label = "phase [deg]";
  magnitude.series = {{"model A", f, model_a.magnitude_db, SeriesStyle::kLine, ""},
                      {"model B", f, model_b.magnitude_db, SeriesStyle::kDashed, ""},
                      {"measured", f_measured, measured.magnitude_db, SeriesStyle::kPoints, ""}};
  phase.series = {{"model A", f, model_a.phase_deg, SeriesStyle::kLine, ""},
                  {"model B", f, model_b.phase_deg, SeriesStyle::kDashed, ""},
                  {"measured", f_measured, measured.phase_deg, SeriesStyle::kPoints, ""}};
  magnitude.vertical_lines.push_back({"crossover", 8.0, LineStyle::kDashed, ""});
  phase.horizontal_lines.push_back({"-180 deg", -180.0, LineStyle::kDashed, "#555555"});
  report.AddPlotRow({magnitude, phase});

  Plot command;
  command.title = "Command with its limit";
  command.x_label = "time [s]";
  command.y_label = "motor voltage [V]";
  std::vector<double> u;
  for (double ti : t) u.push_back(12.0 * std::exp(-20.0 * ti) * std::cos(60.0 * ti));
  command.series.push_back({"tuned FRLQ", t, u, SeriesStyle::kLine, ""});
  command.horizontal_lines.push_back({"+10 V", 10.0, LineStyle::kDashed, ""});
  command.horizontal_lines.push_back({"-10 V", -10.0, LineStyle::kDashed, ""});
  command.y_range = AxisRange{-13.0, 13.0};
  report.AddPlot(command);

  report.AddPreformatted("Configuration",
                         "plant: iibm_axis1\nweights:\n  q: [1, 0, 0]\n  r: 0.01 # <&>\n");
  report.AddKeyValueList("Provenance", {{"version", "0.1.0"},
                                        {"git commit", "0123456789abcdef"},
                                        {"seeds", "42, 43"},
                                        {"date", "2026-12-13T00:00:00Z"}});
  return report;
}

// One chart with one series, as a report on a single design draws: only the first palette colour.
HtmlReport BuildOneSeriesReport() {
  HtmlReport report("Sample report with one design", {});
  report.AddParagraph("One step response, one colour.");
  std::vector<double> t;
  for (int k = 0; k < 1500; ++k) t.push_back(k * 1e-3);
  Plot step;
  step.title = "Step response";
  step.x_label = "time [s]";
  step.y_label = "carriage position [mm]";
  step.series.push_back({"tuned FRLQ", t, StepResponse(t, 0.7, 40.0, 100.0), SeriesStyle::kLine, ""});
  step.horizontal_lines.push_back({"overshoot limit 5 %", 105.0, LineStyle::kDashed, ""});
  report.AddPlot(step);
  return report;
}

// Inserts `insertion` before the first occurrence of `anchor`; fails loudly if it is absent.
std::string InsertBefore(std::string html, const std::string& anchor,
                         const std::string& insertion) {
  const std::size_t at = html.find(anchor);
  if (at == std::string::npos) throw std::runtime_error("anchor not found: " + anchor);
  html.insert(at, insertion);
  return html;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " <output directory>\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const HtmlReport report = BuildSampleReport({});
    const std::string good = report.Render();
    report.WriteFile(dir / "good.html");

    HtmlReportOptions without_chart_js;
    without_chart_js.omit_chart_script_for_testing = true;
    BuildSampleReport(without_chart_js).WriteFile(dir / "no_chart_js.html");

    frlq::WriteFileAtomically(
        dir / "chart_throws.html",
        InsertBefore(good, "<script>\nvar frlqChartSpecs",
                     "<script>window.Chart = function () { throw new Error('deliberately broken "
                     "Chart for the checker self-test'); };</script>\n"));
    frlq::WriteFileAtomically(
        dir / "uncaught_error.html",
        InsertBefore(good, "</body>", "<script>frlqUndefinedFunctionForSelfTest();</script>\n"));
    frlq::WriteFileAtomically(
        dir / "blank_page.html",
        InsertBefore(good, "</head>", "<style>body { visibility: hidden; }</style>\n"));
    BuildOneSeriesReport().WriteFile(dir / "one_series.html");
    std::cout << "wrote 6 pages to " << dir.string() << " (good.html: " << good.size() << " bytes, "
              << report.plot_count() << " plots)\n";
  } catch (const std::exception& error) {
    std::cerr << "frlq_report_browser_sample: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
