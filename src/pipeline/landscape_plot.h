// The objective landscape of a tune result's global verification (landscape.csv, issue 10 item
// 5) as a report chart: a heat map drawn as a grid of coloured points (Chart.js has no heat-map
// type; the report's charts are scatter/line charts, report/plot.h). Feasible grid points are
// coloured by how far their objective is above the optimizer's (bins of f / f*), infeasible ones
// grey, the optimizer's design and the best feasible sample marked.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "report/plot.h"

namespace frlq {

struct LandscapeGrid {
  std::string a_name, b_name;         ///< design variable names (x and y axes)
  bool a_log = false, b_log = false;  ///< logarithmic search scale -> logarithmic axis
  /// One entry per grid point (any order), physical units.
  std::vector<double> a, b;
  std::vector<double> objective;  ///< objective value (physical); may be non-finite
  std::vector<bool> feasible;
  std::string objective_unit;
  /// The optimizer's design (its a and b values) and objective value; objective <= 0 or NaN:
  /// the bins are relative to the best feasible grid value instead.
  double optimum_a = 0.0, optimum_b = 0.0, optimum_objective = 0.0;
  /// The best feasible sample's a and b (its other variables differ from the optimum's).
  std::optional<std::pair<double, double>> best_sample;
  /// Grid points per axis in the CSV (for the caption; larger grids are thinned to at most
  /// kMaxLandscapePointsPerAxis per axis so that no series is downsampled by the report).
  int points_per_axis = 0;
};

/// Grid points per axis drawn at most (44^2 = 1936 < HtmlReportOptions' 2000 points per series).
inline constexpr int kMaxLandscapePointsPerAxis = 44;

/// The chart. Throws ContractError when a, b, objective and feasible differ in length.
report::Plot LandscapePlot(const LandscapeGrid& grid);

}  // namespace frlq
