#include "frf/frf_report.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/input_error.h"
#include "report/html_report.h"
#include "report/plot.h"

namespace frlq::frf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

std::string Percent(double level) {
  std::ostringstream s;
  s << 100.0 * level << " %";
  return s.str();
}

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

FrfBodeCurves ComputeFrfBodeCurves(const FrfEstimate& e) {
  FrfBodeCurves c;
  const Eigen::Index n = e.size();
  c.frequency_hz = ToVector(e.frequency_hz);
  c.magnitude_db.resize(n);
  c.magnitude_lower_db.resize(n);
  c.magnitude_upper_db.resize(n);
  c.phase_deg.resize(n);
  c.phase_lower_deg.resize(n);
  c.phase_upper_deg.resize(n);
  const bool have_radius = e.ci_radius.size() == n;
  double previous = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double modulus = std::abs(e.response[i]);
    // Unwrap in frequency order: add the multiple of 360 deg that brings the wrapped angle
    // closest to the previous point (a jump of exactly 180 deg stays as is).
    double phase = std::arg(e.response[i]) * kDegPerRad;
    if (i > 0) phase += 360.0 * std::round((previous - phase) / 360.0);
    previous = phase;
    c.magnitude_db[i] = 20.0 * std::log10(modulus);
    c.phase_deg[i] = phase;
    const double r = have_radius ? e.ci_radius[i] : kNaN;
    c.magnitude_upper_db[i] = std::isfinite(r) ? 20.0 * std::log10(modulus + r) : kNaN;
    if (std::isfinite(r) && r < modulus) {
      c.magnitude_lower_db[i] = 20.0 * std::log10(modulus - r);
      const double half_width = std::asin(r / modulus) * kDegPerRad;
      c.phase_lower_deg[i] = phase - half_width;
      c.phase_upper_deg[i] = phase + half_width;
    } else {
      c.magnitude_lower_db[i] = c.phase_lower_deg[i] = c.phase_upper_deg[i] = kNaN;
    }
  }
  return c;
}

std::string RenderFrfReport(const FrfEstimate& e, const FrfReportInputs& in) {
  Require(e.size() >= 1, "RenderFrfReport: empty estimate");
  using report::AxisScale;
  using report::Band;
  using report::Plot;
  using report::Series;
  using report::SeriesStyle;
  const FrfBodeCurves c = ComputeFrfBodeCurves(e);
  const std::string unit = in.output_label + " per " + in.input_label;
  const std::string band_label = Percent(e.confidence_level) + " confidence";
  // Periodic estimates sit on discrete excited lines: markers; Welch estimates are dense: lines.
  const SeriesStyle style = e.estimator == FrfEstimator::kPeriodic ? SeriesStyle::kPoints : SeriesStyle::kLine;

  Plot magnitude;
  magnitude.title = "Magnitude";
  magnitude.x_label = "frequency [Hz]";
  magnitude.y_label = "magnitude [dB re 1 " + unit + "]";
  magnitude.x_scale = AxisScale::kLogarithmic;
  magnitude.series.push_back(Series{"estimate |H|", c.frequency_hz, c.magnitude_db, style, "#1f77b4"});
  magnitude.bands.push_back(Band{band_label, c.frequency_hz, c.magnitude_lower_db, c.magnitude_upper_db, "#1f77b4"});
  magnitude.caption = "Band: 20 log10(|H| -+ r), r the radius of the " + band_label +
                      " disc; gaps where the disc contains 0.";

  Plot phase;
  phase.title = "Phase (unwrapped)";
  phase.x_label = "frequency [Hz]";
  phase.y_label = "phase [deg]";
  phase.x_scale = AxisScale::kLogarithmic;
  phase.series.push_back(Series{"estimate arg H", c.frequency_hz, c.phase_deg, style, "#1f77b4"});
  phase.bands.push_back(Band{band_label, c.frequency_hz, c.phase_lower_deg, c.phase_upper_deg, "#1f77b4"});
  phase.caption = "Unwrapped in frequency order; band: arg H -+ asin(r / |H|).";

  Plot coherence;
  coherence.title = "Coherence";
  coherence.x_label = "frequency [Hz]";
  coherence.y_label = "coherence gamma^2 [-]";
  coherence.x_scale = AxisScale::kLogarithmic;
  coherence.y_range = report::AxisRange{0.0, 1.05};
  coherence.series.push_back(Series{"gamma^2", c.frequency_hz, ToVector(e.coherence), style, "#2ca02c"});
  coherence.caption = e.estimator == FrfEstimator::kPeriodic
                          ? "Periodic: 1 / (1 + (n - 1) sd^2 / |H|^2), n the number of averages."
                          : (e.estimator == FrfEstimator::kIndirect ? "Of the reference and the output."
                                                                    : "|P_uy|^2 / (P_uu P_yy).");

  report::HtmlReport page(in.title);
  page.AddParagraph(std::string(ToString(e.estimator)) + " estimate, " + in.input_label + " -> " +
                    in.output_label + ", " + std::to_string(e.size()) + " frequencies, status " +
                    ToString(e.status) + ".");
  page.AddPreformatted("summary", e.BriefReport());
  page.AddHeading(1, "Frequency response");
  page.AddPlotRow({magnitude, phase});
  page.AddPlot(coherence);
  if (e.noise_sd.size() == e.size() && e.nonlinear_sd.size() == e.size()) {
    Plot levels;
    levels.title = "Noise and nonlinear distortion";
    levels.x_label = "frequency [Hz]";
    levels.y_label = "level [dB re 1 " + unit + "]";
    levels.x_scale = AxisScale::kLogarithmic;
    std::vector<double> noise(e.size()), nonlinear(e.size());
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      noise[i] = 20.0 * std::log10(e.noise_sd[i]);         // -inf (gap) when exactly 0
      nonlinear[i] = 20.0 * std::log10(e.nonlinear_sd[i]);
    }
    levels.series.push_back(Series{"estimate |H|", c.frequency_hz, c.magnitude_db, style, "#1f77b4"});
    levels.series.push_back(Series{"noise sd", c.frequency_hz, noise, SeriesStyle::kPoints, "#ff7f0e"});
    levels.series.push_back(Series{"nonlinear distortion sd", c.frequency_hz, nonlinear, SeriesStyle::kPoints, "#d62728"});
    levels.caption = "Standard deviations of the estimate from the spread between periods (noise) and "
                     "between records (noise + stochastic nonlinear distortion); gaps where zero.";
    page.AddPlot(levels);
  }
  if (!in.run.empty()) page.AddKeyValueList("run", in.run);
  if (!in.config_text.empty()) page.AddPreformatted(in.config_path, in.config_text);
  return page.Render();
}

}  // namespace frlq::frf
