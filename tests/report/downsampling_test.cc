#include "report/downsampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/input_error.h"

namespace frlq::report {
namespace {

struct Curve {
  std::vector<double> x, y;
};

// A smooth damped oscillation with one narrow spike and one narrow dip: exactly the features a
// naive stride decimation drops.
Curve SpikyCurve(std::size_t n, std::size_t spike_at, std::size_t dip_at) {
  Curve c;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 1e-4 * static_cast<double>(i);
    c.x.push_back(t);
    c.y.push_back(std::exp(-3.0 * t) * std::sin(40.0 * t));
  }
  c.y[spike_at] = 5.0;
  c.y[dip_at] = -7.0;
  return c;
}

TEST(DownsampleMinMaxTest, ShortCurveIsReturnedUnchanged) {
  const std::vector<double> x = {0, 1, 2}, y = {3, 1, 2};
  const DownsampledCurve d = DownsampleMinMax(x, y, 4);
  EXPECT_EQ(d.x, x);
  EXPECT_EQ(d.y, y);
}

TEST(DownsampleMinMaxTest, KeepsGlobalExtremesEndpointsAndOrder) {
  const std::size_t n = 100000, max_points = 2000;
  const Curve c = SpikyCurve(n, 31337, 77777);
  const DownsampledCurve d = DownsampleMinMax(c.x, c.y, max_points);
  EXPECT_LE(d.x.size(), max_points);
  EXPECT_GE(d.x.size(), max_points - 4);  // uses its budget (2 per bucket + endpoints)
  ASSERT_EQ(d.x.size(), d.y.size());
  EXPECT_EQ(d.x.front(), c.x.front());
  EXPECT_EQ(d.x.back(), c.x.back());
  EXPECT_TRUE(std::is_sorted(d.x.begin(), d.x.end()));
  EXPECT_EQ(*std::max_element(d.y.begin(), d.y.end()), 5.0);
  EXPECT_EQ(*std::min_element(d.y.begin(), d.y.end()), -7.0);
  // The spike keeps its abscissa.
  const auto spike = std::find(d.y.begin(), d.y.end(), 5.0);
  EXPECT_EQ(d.x[static_cast<std::size_t>(spike - d.y.begin())], c.x[31337]);
}

TEST(DownsampleMinMaxTest, EverySampleIsFromTheInput) {
  const Curve c = SpikyCurve(5000, 10, 4000);
  const DownsampledCurve d = DownsampleMinMax(c.x, c.y, 100);
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(std::llround(d.x[k] / 1e-4));
    ASSERT_LT(i, c.x.size());
    EXPECT_EQ(d.y[k], c.y[i]) << "sample " << k;
  }
}

TEST(DownsampleMinMaxTest, NonFiniteGapSurvivesWithinBudget) {
  Curve c = SpikyCurve(10000, 1, 2);
  for (std::size_t i = 5000; i < 5020; ++i) c.y[i] = std::nan("");
  const DownsampledCurve d = DownsampleMinMax(c.x, c.y, 300);
  EXPECT_LE(d.x.size(), 300u);
  EXPECT_TRUE(std::any_of(d.y.begin(), d.y.end(), [](double v) { return std::isnan(v); }));
}

TEST(DownsampleMinMaxTest, RejectsMismatchedLengthsAndTinyBudgets) {
  EXPECT_THROW(DownsampleMinMax({1, 2}, {1}, 10), ContractError);
  EXPECT_THROW(DownsampleMinMax({1, 2, 3, 4, 5}, {1, 2, 3, 4, 5}, 3), ContractError);
}

}  // namespace
}  // namespace frlq::report
