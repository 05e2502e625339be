#include "linear/uniform_step_metrics.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/input_error.h"

namespace frlq {
namespace {

// Last index k with |sign y_k - r| > band (the accumulator's Band::t0/e0), or -1.
// Scans back in chunks of 8 with a branch-free test per chunk (vectorized), then sample by
// sample inside the chunk that has one.
Eigen::Index LastOutside(const Eigen::Ref<const Eigen::VectorXd>& y, double sign, double r,
                         double band) {
  constexpr Eigen::Index kChunk = 8;
  const double* data = y.data();
  Eigen::Index end = y.size();  // samples [end, N) are inside
  while (end >= kChunk) {
    const double* chunk = data + end - kChunk;
    bool any = false;
    for (Eigen::Index i = 0; i < kChunk; ++i) any |= std::abs(sign * chunk[i] - r) > band;
    if (any) break;
    end -= kChunk;
  }
  for (Eigen::Index k = end - 1; k >= 0; --k) {
    const double e = sign * data[k] - r;
    if ((e < 0.0 ? -e : e) > band) return k;
  }
  return -1;
}

// StepMetricsAccumulator::SettlingTime with the band state read off the last outside index.
std::optional<double> SettlingTime(const Eigen::Ref<const Eigen::VectorXd>& y, double sign,
                                   double r, double band, double T) {
  const Eigen::Index N = y.size();
  const Eigen::Index k = LastOutside(y, sign, r, band);
  if (k < 0) return 0.0;             // never outside: settled at the first sample (t_0 = 0)
  if (k == N - 1) return std::nullopt;  // outside at the last sample
  const double t0 = static_cast<double>(k) * T, t1 = static_cast<double>(k + 1) * T;
  const double e0 = sign * y[k] - r, e1 = sign * y[k + 1] - r;
  const double edge = e0 > 0.0 ? band : -band;
  const double fraction = (e0 - edge) / (e0 - e1);
  return t0 + fraction * (t1 - t0);
}

// First index k >= from with pred(y[k]) (N when none): chunks of 8 tested branch-free
// (vectorized), then sample by sample inside the chunk that has one. A response that never
// reaches a rise level, or peaks at the last sample, is otherwise a 1500-sample branchy scan.
template <typename Predicate>
Eigen::Index FirstIndex(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Index from,
                        const Predicate& pred) {
  constexpr Eigen::Index kChunk = 8;
  const double* data = y.data();
  const Eigen::Index N = y.size();
  Eigen::Index k = from;
  while (k + kChunk <= N) {
    bool any = false;
    for (Eigen::Index i = 0; i < kChunk; ++i) any |= pred(data[k + i]);
    if (any) break;
    k += kChunk;
  }
  for (; k < N; ++k) {
    if (pred(data[k])) return k;
  }
  return N;
}

// StepMetricsAccumulator::Cross: first sample with z >= level, interpolated from the previous.
std::optional<double> FirstCrossing(const Eigen::Ref<const Eigen::VectorXd>& y, double sign,
                                    double level, double T) {
  const Eigen::Index N = y.size();
  const Eigen::Index first = FirstIndex(y, 0, [&](double v) { return sign * v >= level; });
  for (Eigen::Index k = first; k < N; ++k) {
    const double z = sign * y[k];
    if (z < level) continue;
    const double t = static_cast<double>(k) * T;
    if (k == 0) return t;
    const double last_time = static_cast<double>(k - 1) * T, last_z = sign * y[k - 1];
    return last_time + (level - last_z) / (z - last_z) * (t - last_time);
  }
  return std::nullopt;
}

}  // namespace

UniformStepMetrics ComputeUniformStepMetrics(const Eigen::Ref<const Eigen::VectorXd>& y,
                                             const Eigen::Ref<const Eigen::VectorXd>& u,
                                             double sample_time_s, double target,
                                             const StepMetricsOptions& options,
                                             double envelope_from_s) {
  const Eigen::Index N = y.size();
  const double T = sample_time_s;
  if (!(N >= 2 && u.size() == N && T > 0.0 && std::isfinite(T) && std::isfinite(target) &&
        target != 0.0)) {
    throw ContractError(
        "ComputeUniformStepMetrics: need y and u of the same length >= 2, a finite positive "
        "sample time and a finite nonzero target");
  }
  UniformStepMetrics result;
  // Envelope: the samples from the first with t_k > envelope_from_s on (t_k is nondecreasing in
  // k, so the index found by the scan starting two samples early is exact).
  Eigen::Index from = 0;
  if (envelope_from_s >= 0.0) {
    const double guess = std::floor(envelope_from_s / T) - 2.0;
    from = guess > 0.0 ? static_cast<Eigen::Index>(std::min(guess, static_cast<double>(N))) : 0;
    while (from < N && !(static_cast<double>(from) * T > envelope_from_s)) ++from;
  } else if (!(envelope_from_s < 0.0)) {  // NaN: no sample has t > NaN
    from = N;
  }

  // Finite iff y·0 and u·0 sum to 0 (inf·0 and NaN give NaN): a vectorized reduction, where
  // Eigen's allFinite() is a scalar loop with an early exit (40 % of this function's time).
  const double zero = (y.array() * 0.0).sum() + (u.array() * 0.0).sum();
  if (!(zero == 0.0)) {
    // Non-finite samples: comparisons with NaN make the order matter; take the accumulator.
    StepMetricsAccumulator accumulator(target, options);
    double envelope = 0.0;
    for (Eigen::Index k = 0; k < N; ++k) {
      accumulator.Add(static_cast<double>(k) * T, y[k], u[k]);
      if (k >= from) envelope = std::max(envelope, std::abs(y[k] - target));
    }
    result.metrics = accumulator.Finish();
    result.envelope = envelope;
    return result;
  }
  if (from < N) result.envelope = (y.tail(N - from).array() - target).abs().maxCoeff();

  const double sign = target > 0.0 ? 1.0 : -1.0;
  const double r = std::abs(target);
  // Peak: the first sample at the largest z = sign y (the accumulator replaces its peak only on
  // a strictly larger z); its value is that sample's (so even the sign of a zero agrees).
  const double largest = sign > 0.0 ? y.maxCoeff() : -y.minCoeff();
  const double smallest = sign > 0.0 ? y.minCoeff() : -y.maxCoeff();
  const Eigen::Index peak_index =
      std::min(N - 1, FirstIndex(y, 0, [&](double v) { return sign * v == largest; }));
  const double peak = sign * y[peak_index];

  StepMetrics& m = result.metrics;
  const double last_time = static_cast<double>(N - 1) * T;
  m.target = target;
  m.final_value = y[N - 1];
  m.horizon_s = last_time - 0.0;
  m.peak_value = sign * peak;
  m.peak_time_s = static_cast<double>(peak_index) * T;
  m.overshoot_fraction = std::max(0.0, (peak - r) / r);
  m.undershoot_fraction = std::max(0.0, -smallest) / r;
  m.steady_state_error = std::abs(y[N - 1] - target);
  m.settling_time_absolute_s = SettlingTime(y, sign, r, options.absolute_band, T);
  m.absolute_status = m.settling_time_absolute_s ? SettlingStatus::kSettled
                                                 : SettlingStatus::kNotSettledWithinHorizon;
  m.settling_time_relative_s = SettlingTime(y, sign, r, options.relative_band * r, T);
  m.relative_status = m.settling_time_relative_s ? SettlingStatus::kSettled
                                                 : SettlingStatus::kNotSettledWithinHorizon;
  const std::optional<double> low = FirstCrossing(y, sign, options.rise_low * r, T);
  const std::optional<double> high = FirstCrossing(y, sign, options.rise_high * r, T);
  if (low && high) m.rise_time_s = *high - *low;
  m.peak_input = std::max(0.0, u.cwiseAbs().maxCoeff());
  return result;
}

}  // namespace frlq
