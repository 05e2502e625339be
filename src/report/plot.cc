#include "report/plot.h"

#include <cmath>

#include "report/html_text.h"

namespace frlq::report {

Band Band::Constant(std::string label, double x_begin, double x_end, double lower, double upper,
                    std::string color) {
  Band band;
  band.label = std::move(label);
  band.x = {x_begin, x_end};
  band.lower = {lower, lower};
  band.upper = {upper, upper};
  band.color = std::move(color);
  return band;
}

namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

bool RangeIsValid(const AxisRange& range, AxisScale scale, const std::string& what,
                  std::string* error) {
  if (!std::isfinite(range.min) || !std::isfinite(range.max) || !(range.min < range.max)) {
    return Fail(error, what + " is [" + FormatRoundTrip(range.min) + ", " +
                           FormatRoundTrip(range.max) + "]; expected finite min < max");
  }
  if (scale == AxisScale::kLogarithmic && range.min <= 0.0) {
    return Fail(error, what + " has min " + FormatRoundTrip(range.min) +
                           " on a logarithmic axis; expected min > 0");
  }
  return true;
}

}  // namespace

bool Plot::IsValid(std::string* error) const {
  const std::string name = "plot '" + title + "'";
  for (const Series& s : series) {
    if (s.x.size() != s.y.size()) {
      return Fail(error, name + ": series '" + s.label + "' has " + std::to_string(s.x.size()) +
                             " x values but " + std::to_string(s.y.size()) + " y values");
    }
  }
  for (const Band& b : bands) {
    if (b.lower.size() != b.x.size() || b.upper.size() != b.x.size()) {
      return Fail(error, name + ": band '" + b.label + "' has " + std::to_string(b.x.size()) +
                             " x values, " + std::to_string(b.lower.size()) + " lower and " +
                             std::to_string(b.upper.size()) + " upper values; expected equal");
    }
  }
  for (const HorizontalLine& line : horizontal_lines) {
    if (!std::isfinite(line.y)) {
      return Fail(error, name + ": horizontal line '" + line.label +
                             "' at y = " + FormatRoundTrip(line.y) + "; expected a finite value");
    }
  }
  for (const VerticalLine& line : vertical_lines) {
    if (!std::isfinite(line.x)) {
      return Fail(error, name + ": vertical line '" + line.label +
                             "' at x = " + FormatRoundTrip(line.x) + "; expected a finite value");
    }
  }
  if (x_range && !RangeIsValid(*x_range, x_scale, name + ": x_range", error)) return false;
  if (y_range && !RangeIsValid(*y_range, y_scale, name + ": y_range", error)) return false;
  return true;
}

}  // namespace frlq::report
