// Tests of the landscape chart of a tune result's global verification: every grid point lands in
// exactly one series (bins of f / f*, below-optimum, infeasible), the bins hold the ratios their
// labels name, markers and axes, thinning of large grids below the report's per-series limit.
#include "pipeline/landscape_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "core/input_error.h"

namespace frlq {
namespace {

// A points x points grid over [1, 100] x [0, 1] with objective f = f* (1 + d), d random >= 0,
// some infeasible, a few below f* (as after an optimizer stopped early).
LandscapeGrid RandomGrid(int points, std::uint64_t seed, int* infeasible, int* below) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  LandscapeGrid g;
  g.a_name = "kp_per_m";
  g.b_name = "zeta";
  g.a_log = true;
  g.objective_unit = "m";
  g.optimum_objective = 2.0;
  g.optimum_a = 10.0;
  g.optimum_b = 0.5;
  g.points_per_axis = points;
  *infeasible = *below = 0;
  for (int i = 0; i < points; ++i) {
    for (int j = 0; j < points; ++j) {
      g.a.push_back(std::pow(10.0, 2.0 * i / (points - 1)));
      g.b.push_back(static_cast<double>(j) / (points - 1));
      const double u = unit(rng);
      const bool feasible = u > 0.3;
      double f = 2.0 * (1.0 + 3.0 * unit(rng) * unit(rng));
      if (u > 0.95) {
        f = 1.9;  // below the optimizer's objective
        ++*below;
      }
      if (u < 0.05) f = std::numeric_limits<double>::infinity();  // not evaluable
      g.objective.push_back(f);
      g.feasible.push_back(feasible);
      *infeasible += feasible && std::isfinite(f) ? 0 : 1;
    }
  }
  return g;
}

int PointsIn(const report::Plot& plot, bool markers) {
  int n = 0;
  for (const report::Series& s : plot.series) {
    const bool marker = s.label.rfind("optimizer's design", 0) == 0 ||
                        s.label.rfind("best feasible sample", 0) == 0;
    if (marker == markers) n += static_cast<int>(s.x.size());
  }
  return n;
}

TEST(LandscapePlotTest, EveryGridPointIsInExactlyOneSeriesOfTheRightBin) {
  for (int draw = 0; draw < 20; ++draw) {
    int infeasible = 0, below = 0;
    const LandscapeGrid g = RandomGrid(5 + draw, 100 + draw, &infeasible, &below);
    const report::Plot plot = LandscapePlot(g);
    std::string error;
    ASSERT_TRUE(plot.IsValid(&error)) << error;
    EXPECT_EQ(PointsIn(plot, false), static_cast<int>(g.a.size()));
    EXPECT_EQ(PointsIn(plot, true), 1);  // the optimizer's design only (no best sample given)
    EXPECT_EQ(plot.x_scale, report::AxisScale::kLogarithmic);
    EXPECT_EQ(plot.y_scale, report::AxisScale::kLinear);
    for (const report::Series& s : plot.series) {
      if (s.label.rfind("infeasible", 0) == 0) EXPECT_EQ(static_cast<int>(s.x.size()), infeasible);
      if (s.label.find("BELOW") != std::string::npos) {
        EXPECT_EQ(static_cast<int>(s.x.size()), below);
      }
      // A bin's points have the ratios its label names: look each point up in the grid.
      if (s.label.rfind("feasible, within 0.1 %", 0) == 0) {
        for (std::size_t k = 0; k < s.x.size(); ++k) {
          for (std::size_t p = 0; p < g.a.size(); ++p) {
            if (g.a[p] == s.x[k] && g.b[p] == s.y[k]) {
              EXPECT_LE(g.objective[p] / g.optimum_objective, 1.001);
            }
          }
        }
      }
    }
    ASSERT_EQ(plot.vertical_lines.size(), 1u);
    EXPECT_EQ(plot.vertical_lines[0].x, 10.0);
    EXPECT_EQ(plot.horizontal_lines[0].y, 0.5);
  }
}

TEST(LandscapePlotTest, LargeGridsAreThinnedBelowTheReportsPerSeriesLimit) {
  int infeasible = 0, below = 0;
  const LandscapeGrid g = RandomGrid(201, 7, &infeasible, &below);
  const report::Plot plot = LandscapePlot(g);
  std::set<double> a, b;
  for (const report::Series& s : plot.series) {
    EXPECT_LE(s.x.size(), 2000u) << s.label;
    if (s.x.size() > 1) {
      a.insert(s.x.begin(), s.x.end());
      b.insert(s.y.begin(), s.y.end());
    }
  }
  EXPECT_LE(static_cast<int>(a.size()), kMaxLandscapePointsPerAxis);
  EXPECT_LE(static_cast<int>(b.size()), kMaxLandscapePointsPerAxis);
  EXPECT_GE(static_cast<int>(b.size()), kMaxLandscapePointsPerAxis / 2);
  EXPECT_TRUE(b.count(0.0) && b.count(1.0));  // the ends are kept
  EXPECT_NE(plot.caption.find("thinned"), std::string::npos);
}

TEST(LandscapePlotTest, MissingOptimumDrawsNoMarkerAndBinsAgainstTheBestGridPoint) {
  int infeasible = 0, below = 0;
  LandscapeGrid g = RandomGrid(6, 3, &infeasible, &below);
  g.optimum_objective = std::nan("");
  g.optimum_a = std::nan("");
  g.best_sample = std::make_pair(20.0, 0.25);
  const report::Plot plot = LandscapePlot(g);
  std::string error;
  EXPECT_TRUE(plot.IsValid(&error)) << error;
  EXPECT_TRUE(plot.vertical_lines.empty());
  EXPECT_EQ(PointsIn(plot, true), 1);  // the best sample only
  EXPECT_EQ(PointsIn(plot, false), static_cast<int>(g.a.size()));
  for (const report::Series& s : plot.series) {
    EXPECT_EQ(s.label.find("BELOW"), std::string::npos);  // no optimum to be below
  }
  g.feasible.pop_back();
  EXPECT_THROW(LandscapePlot(g), ContractError);
}

}  // namespace
}  // namespace frlq
