#include "report/downsampling.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/input_error.h"

namespace frlq::report {

DownsampledCurve DownsampleMinMax(const std::vector<double>& x, const std::vector<double>& y,
                                  std::size_t max_points) {
  Require(x.size() == y.size(), "DownsampleMinMax: x has " + std::to_string(x.size()) +
                                    " samples but y has " + std::to_string(y.size()));
  Require(max_points >= 4,
          "DownsampleMinMax: max_points must be >= 4, got " + std::to_string(max_points));
  const std::size_t n = x.size();
  if (n <= max_points) return {x, y};

  // The first and last samples are always kept (the curve keeps its x extent); the interior
  // samples 1..n-2 are split into equal-count buckets, each contributing its min and max (and one
  // non-finite sample if it has any, so that gaps stay gaps). A plotted line through min and max
  // of each bucket covers the same vertical extent as the full curve at screen resolution.
  const bool has_non_finite =
      std::any_of(y.begin(), y.end(), [](double v) { return !std::isfinite(v); });
  const std::size_t per_bucket = has_non_finite ? 3 : 2;
  const std::size_t bucket_count = std::max<std::size_t>(1, (max_points - 2) / per_bucket);
  const std::size_t interior = n - 2;

  std::vector<std::size_t> kept;
  kept.reserve(bucket_count * per_bucket + 2);
  kept.push_back(0);
  for (std::size_t b = 0; b < bucket_count; ++b) {
    const std::size_t begin = 1 + b * interior / bucket_count;
    const std::size_t end = 1 + (b + 1) * interior / bucket_count;
    if (begin >= end) continue;
    std::size_t min_index = end, max_index = end, non_finite_index = end;
    for (std::size_t i = begin; i < end; ++i) {
      if (!std::isfinite(y[i])) {
        if (non_finite_index == end) non_finite_index = i;
        continue;
      }
      if (min_index == end || y[i] < y[min_index]) min_index = i;
      if (max_index == end || y[i] > y[max_index]) max_index = i;
    }
    std::size_t bucket_kept[3];
    std::size_t count = 0;
    for (std::size_t index : {min_index, max_index, non_finite_index}) {
      if (index != end) bucket_kept[count++] = index;
    }
    std::sort(bucket_kept, bucket_kept + count);
    for (std::size_t k = 0; k < count; ++k) {
      if (kept.back() != bucket_kept[k]) kept.push_back(bucket_kept[k]);
    }
  }
  if (kept.back() != n - 1) kept.push_back(n - 1);

  DownsampledCurve result;
  result.x.reserve(kept.size());
  result.y.reserve(kept.size());
  for (std::size_t index : kept) {
    result.x.push_back(x[index]);
    result.y.push_back(y[index]);
  }
  return result;
}

}  // namespace frlq::report
