#include "pipeline/landscape_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/input_error.h"
#include "report/html_text.h"

namespace frlq {
namespace {

// Upper edges of the feasible bins, as ratios f / f*; the last bin is open. Dark = near the
// optimum (a sequential palette, viridis-like, readable in grey too).
constexpr double kBinEdges[] = {1.001, 1.01, 1.05, 1.2, 1.5, 2.0};
const char* const kBinColors[] = {"#440154", "#3b528b", "#21918c", "#5ec962",
                                  "#b5de2b", "#fde725", "#fff3a0"};
constexpr int kBins = 7;

std::string Percent(double ratio) {
  return report::FormatSignificant(100.0 * (ratio - 1.0), 3) + " %";
}

// Every k-th distinct grid value of an axis so that at most kMaxLandscapePointsPerAxis remain
// (the first and last kept).
std::set<double> Thinned(const std::vector<double>& values) {
  const std::set<double> all(values.begin(), values.end());
  const int n = static_cast<int>(all.size());
  if (n <= kMaxLandscapePointsPerAxis) return all;
  const int step = (n + kMaxLandscapePointsPerAxis - 2) / (kMaxLandscapePointsPerAxis - 1);
  std::set<double> kept;
  int k = 0;
  for (double v : all) {
    if (k % step == 0 || k == n - 1) kept.insert(v);
    ++k;
  }
  return kept;
}

}  // namespace

report::Plot LandscapePlot(const LandscapeGrid& g) {
  const std::size_t n = g.a.size();
  Require(g.b.size() == n && g.objective.size() == n && g.feasible.size() == n,
          "LandscapePlot: a, b, objective and feasible must have equal lengths");
  double reference = g.optimum_objective;
  bool relative_to_grid = false;
  if (!(std::isfinite(reference) && reference > 0.0)) {
    relative_to_grid = true;
    reference = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) {
      if (g.feasible[k] && std::isfinite(g.objective[k]) && g.objective[k] > 0.0) {
        reference = std::min(reference, g.objective[k]);
      }
    }
  }
  const std::set<double> keep_a = Thinned(g.a), keep_b = Thinned(g.b);
  const bool thinned = keep_a.size() < std::set<double>(g.a.begin(), g.a.end()).size() ||
                       keep_b.size() < std::set<double>(g.b.begin(), g.b.end()).size();

  std::vector<report::Series> bins(kBins);
  report::Series infeasible{
      "infeasible (or not evaluable)", {}, {}, report::SeriesStyle::kPoints, "#bdbdbd"};
  const std::string base = relative_to_grid ? "best feasible grid point" : "optimum";
  for (int i = 0; i < kBins; ++i) {
    const double lower = i == 0 ? 1.0 : kBinEdges[i - 1];
    bins[i].label = i < kBins - 1 ? "feasible, " + Percent(lower) + " .. " + Percent(kBinEdges[i]) +
                                        " above the " + base
                                  : "feasible, more than " + Percent(lower) + " above";
    if (i == 0) bins[i].label = "feasible, within " + Percent(kBinEdges[0]) + " of the " + base;
    bins[i].style = report::SeriesStyle::kPoints;
    bins[i].color = kBinColors[i];
  }
  // Feasible points below the optimum (a sample better than the optimizer's design lies in
  // this plane only if the optimizer stopped early): a bin of their own, red, so they show.
  report::Series below{
      "feasible, BELOW the optimizer's objective", {}, {}, report::SeriesStyle::kPoints, "#d62728"};
  for (std::size_t k = 0; k < n; ++k) {
    if (!keep_a.count(g.a[k]) || !keep_b.count(g.b[k])) continue;
    const bool ok = g.feasible[k] && std::isfinite(g.objective[k]);
    if (!ok) {
      infeasible.x.push_back(g.a[k]);
      infeasible.y.push_back(g.b[k]);
      continue;
    }
    const double ratio = g.objective[k] / reference;
    report::Series* target = nullptr;
    if (!relative_to_grid && ratio < 1.0 - 1e-9) {
      target = &below;
    } else {
      int bin = 0;
      while (bin < kBins - 1 && ratio > kBinEdges[bin]) ++bin;
      target = &bins[bin];
    }
    target->x.push_back(g.a[k]);
    target->y.push_back(g.b[k]);
  }

  report::Plot plot;
  plot.title = "Objective landscape over " + g.a_name + " and " + g.b_name +
               " (other variables at the optimum)";
  plot.x_label = g.a_name;
  plot.y_label = g.b_name;
  plot.x_scale = g.a_log ? report::AxisScale::kLogarithmic : report::AxisScale::kLinear;
  plot.y_scale = g.b_log ? report::AxisScale::kLogarithmic : report::AxisScale::kLinear;
  // Markers first in the legend; Chart.js draws later datasets on top, so they go last.
  for (report::Series& s : bins) {
    if (!s.x.empty()) plot.series.push_back(std::move(s));
  }
  if (!below.x.empty()) plot.series.push_back(std::move(below));
  if (!infeasible.x.empty()) plot.series.push_back(std::move(infeasible));
  if (g.best_sample && std::isfinite(g.best_sample->first) &&
      std::isfinite(g.best_sample->second)) {
    plot.series.push_back({"best feasible sample (its other variables differ)",
                           {g.best_sample->first},
                           {g.best_sample->second},
                           report::SeriesStyle::kPoints,
                           "#ff7f0e"});
  }
  if (std::isfinite(g.optimum_a) && std::isfinite(g.optimum_b)) {
    plot.series.push_back({"optimizer's design",
                           {g.optimum_a},
                           {g.optimum_b},
                           report::SeriesStyle::kPoints,
                           "#000000"});
    plot.vertical_lines.push_back(
        {"optimizer's " + g.a_name, g.optimum_a, report::LineStyle::kDashed, "#000000"});
    plot.horizontal_lines.push_back(
        {"optimizer's " + g.b_name, g.optimum_b, report::LineStyle::kDashed, "#000000"});
  }
  plot.caption =
      "Each point is one grid design (" + std::to_string(g.points_per_axis) + " x " +
      std::to_string(g.points_per_axis) + " grid" +
      (thinned ? ", thinned to at most " + std::to_string(kMaxLandscapePointsPerAxis) +
                     " per axis for drawing"
               : "") +
      ") evaluated with the optimizer's objective and constraints; colour = objective relative "
      "to the " +
      (relative_to_grid
           ? std::string("best feasible grid point")
           : "optimizer's objective " + report::FormatSignificant(g.optimum_objective, 6) + " " +
                 g.objective_unit) +
      "; grey = violates a constraint beyond the optimizer's tolerance. Dashed lines cross at "
      "the optimizer's design.";
  return plot;
}

}  // namespace frlq
