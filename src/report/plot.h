// Plot description for self-contained HTML reports: data series, spec-envelope bands and limit
// lines on linear or logarithmic axes. Pure data, no frlq-specific types; HtmlReport renders it
// with the inlined Chart.js (see html_report.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace frlq::report {

/// How a data series is drawn.
enum class SeriesStyle {
  kLine,    ///< solid line through the points (simulated responses, model Bode curves)
  kDashed,  ///< dashed line (a second design, a reference or paper curve)
  kPoints,  ///< markers only, no line (measured data, margin markers)
};

/// One curve or point set. x and y must have equal length. Series longer than
/// HtmlReportOptions::max_points_per_series are downsampled with DownsampleMinMax (extremes kept).
/// Non-finite y values (NaN, +-inf) are drawn as gaps (Chart.js JSON cannot carry NaN: they are
/// emitted as null). On a logarithmic axis non-positive values are also emitted as null (log
/// undefined), i.e. shown as gaps.
struct Series {
  std::string label;      ///< legend text; HTML-escaped on output
  std::vector<double> x;  ///< abscissa, in the plot's x_label units
  std::vector<double> y;  ///< ordinate, in the plot's y_label units; same length as x
  SeriesStyle style = SeriesStyle::kLine;
  /// CSS colour ("#1f77b4", "rgb(…)"); empty: next colour of the default palette.
  std::string color;
};

/// Shaded region between a lower and an upper curve over x (a spec envelope, e.g. the settling
/// band: the target +- the spec's band from the settling time on). lower/upper have x's length; use
/// Band::Constant for constant limits over an x interval. Bands longer than
/// HtmlReportOptions::max_points_per_series are decimated uniformly (lower and upper must share
/// their x, so the min/max selection of series does not apply; envelopes are smooth).
struct Band {
  std::string label;
  std::vector<double> x;
  std::vector<double> lower;
  std::vector<double> upper;
  /// CSS colour of the fill (drawn semi-transparent); empty: light green (allowed region).
  std::string color;

  /// Constant limits lower..upper over [x_begin, x_end].
  static Band Constant(std::string label, double x_begin, double x_end, double lower, double upper,
                       std::string color = "");
};

/// Line style of a limit line.
enum class LineStyle { kSolid, kDashed };

/// Horizontal limit line y = value across the whole plot (overshoot limit, command limit +-V).
struct HorizontalLine {
  std::string label;
  double y = 0.0;
  LineStyle style = LineStyle::kDashed;
  std::string color;  ///< empty: dark red
};

/// Vertical line x = value across the whole plot (settling-time limit, crossover frequency).
struct VerticalLine {
  std::string label;
  double x = 0.0;
  LineStyle style = LineStyle::kDashed;
  std::string color;  ///< empty: dark red
};

enum class AxisScale { kLinear, kLogarithmic };

/// Closed axis interval [min, max]; min < max, both finite (and > 0 on a log axis).
struct AxisRange {
  double min = 0.0;
  double max = 1.0;
};

/// One chart. Lines are drawn across the explicit range when given, otherwise across the extent
/// of the series and bands.
struct Plot {
  std::string title;
  std::string x_label;  ///< with units, e.g. "time [s]", "frequency [Hz]"
  std::string y_label;  ///< with units, e.g. "position [mm]", "magnitude [dB]"
  AxisScale x_scale = AxisScale::kLinear;
  AxisScale y_scale = AxisScale::kLinear;
  std::vector<Series> series;
  std::vector<Band> bands;
  std::vector<HorizontalLine> horizontal_lines;
  std::vector<VerticalLine> vertical_lines;
  std::optional<AxisRange> x_range;  ///< empty: fit to data
  std::optional<AxisRange> y_range;  ///< empty: fit to data
  std::string caption;               ///< optional text under the chart

  /// False (with a message naming the plot, element and value) when a series or band has
  /// mismatched lengths, a range is empty/non-finite or non-positive on a log axis, or a limit
  /// line is non-finite.
  bool IsValid(std::string* error) const;
};

}  // namespace frlq::report
