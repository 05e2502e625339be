// Min/max-preserving downsampling of a sampled curve so reports stay small (a few MB) without
// hiding peaks: each bucket keeps its minimum and maximum sample in their original order.
#pragma once

#include <cstddef>
#include <vector>

namespace frlq::report {

struct DownsampledCurve {
  std::vector<double> x;
  std::vector<double> y;
};

/// Returns the curve unchanged when x.size() <= max_points. Otherwise splits the samples into
/// equal-count buckets and keeps, per bucket, the samples with the smallest and largest y (in
/// original order), plus the first and the last sample, so the result has at most max_points
/// points and keeps the global extremes. A bucket containing a non-finite y also keeps one such
/// sample so that gaps survive. Throws ContractError if x and y differ in length or
/// max_points < 4.
DownsampledCurve DownsampleMinMax(const std::vector<double>& x, const std::vector<double>& y,
                                  std::size_t max_points);

}  // namespace frlq::report
