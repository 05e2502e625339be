#include "report/continuous_phase.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/input_error.h"
#include "report/html_text.h"

namespace frlq::report {

bool PhaseCurveOptions::IsValid(std::string* error) const {
  const auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!(max_step_deg >= 1.0 && max_step_deg <= 90.0)) {
    return fail("PhaseCurveOptions.max_step_deg is " + FormatRoundTrip(max_step_deg) +
                "; expected 1..90");
  }
  if (max_bisections < 1 || max_bisections > 60) {
    return fail("PhaseCurveOptions.max_bisections is " + std::to_string(max_bisections) +
                "; expected 1..60");
  }
  if (max_points < 2) {
    return fail("PhaseCurveOptions.max_points is " + std::to_string(max_points) +
                "; expected >= 2");
  }
  return true;
}

std::vector<double> UnwrapPhaseDeg(const std::vector<double>& phase_deg) {
  std::vector<double> out(phase_deg.size());
  bool have_previous = false;
  double previous = 0.0;
  for (std::size_t i = 0; i < phase_deg.size(); ++i) {
    double value = phase_deg[i];
    if (!std::isfinite(value)) {
      out[i] = value;
      continue;
    }
    if (have_previous) value -= 360.0 * std::floor((value - previous + 180.0) / 360.0);
    out[i] = value;
    previous = value;
    have_previous = true;
  }
  return out;
}

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

bool Usable(std::complex<double> h) {
  return std::isfinite(h.real()) && std::isfinite(h.imag()) && std::abs(h) > 0.0;
}

double Midpoint(double a, double b) { return a > 0.0 && b > 0.0 ? std::sqrt(a * b) : 0.5 * (a + b); }

struct Sample {
  double f;
  std::complex<double> h;
};

}  // namespace

FrequencyResponseCurve ContinuousFrequencyResponse(
    const std::function<std::complex<double>(double)>& response,
    const std::vector<double>& grid, const PhaseCurveOptions& options,
    const std::vector<double>& critical_frequencies) {
  std::string error;
  const bool valid = options.IsValid(&error);
  Require(valid, "ContinuousFrequencyResponse: " + error);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    Require(std::isfinite(grid[i]) && (i == 0 || grid[i] > grid[i - 1]),
            "ContinuousFrequencyResponse: frequencies[" + std::to_string(i) + "] = " +
                FormatRoundTrip(grid[i]) + "; expected finite and strictly increasing");
  }
  FrequencyResponseCurve curve;
  if (grid.empty()) return curve;
  std::vector<double> frequencies = grid;
  for (double f : critical_frequencies) {
    if (std::isfinite(f) && f > grid.front() && f < grid.back()) frequencies.push_back(f);
  }
  std::sort(frequencies.begin(), frequencies.end());
  frequencies.erase(std::unique(frequencies.begin(), frequencies.end()), frequencies.end());

  // Refine each grid interval depth-first so that the points come out in increasing order:
  // `pending` holds the right ends still to be reached from the current left end.
  std::vector<Sample> samples;
  samples.push_back({frequencies[0], response(frequencies[0])});
  const double max_step_rad = options.max_step_deg / kDegPerRad;
  for (std::size_t k = 1; k < frequencies.size(); ++k) {
    struct Pending {
      Sample right;
      int depth;
    };
    std::vector<Pending> pending{{{frequencies[k], response(frequencies[k])}, 0}};
    while (!pending.empty()) {
      const Sample left = samples.back();
      const Pending top = pending.back();
      const bool both_usable = Usable(left.h) && Usable(top.right.h);
      const bool turns_fast =
          both_usable && std::abs(std::arg(top.right.h / left.h)) > max_step_rad;
      const std::size_t points_so_far =
          samples.size() + pending.size() + (frequencies.size() - 1 - k);
      if (turns_fast && top.depth < options.max_bisections &&
          points_so_far < options.max_points) {
        const double f = Midpoint(left.f, top.right.f);
        if (f > left.f && f < top.right.f) {
          // Both halves are one level deeper: the depth belongs to the interval ending at a
          // pending point.
          pending.back().depth = top.depth + 1;
          pending.push_back({{f, response(f)}, top.depth + 1});
          continue;
        }
      }
      if (turns_fast) ++curve.unresolved_intervals;
      samples.push_back(top.right);
      pending.pop_back();
    }
  }

  bool have_previous = false;
  double phase = 0.0;
  std::complex<double> previous;
  for (const Sample& s : samples) {
    curve.frequency.push_back(s.f);
    if (!Usable(s.h)) {
      curve.magnitude_db.push_back(std::abs(s.h) == 0.0 ? -std::numeric_limits<double>::infinity()
                                                         : std::numeric_limits<double>::quiet_NaN());
      curve.phase_deg.push_back(std::numeric_limits<double>::quiet_NaN());
      have_previous = false;
      continue;
    }
    // The principal increment arg(H_k / H_{k-1}) is the true phase change when the interval
    // turns by less than 180 deg, which the refinement ensures.
    phase = have_previous ? phase + std::arg(s.h / previous) : std::arg(s.h);
    previous = s.h;
    have_previous = true;
    curve.magnitude_db.push_back(20.0 * std::log10(std::abs(s.h)));
    curve.phase_deg.push_back(phase * kDegPerRad);
  }
  return curve;
}

}  // namespace frlq::report
