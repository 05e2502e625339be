#include "linear/step_metrics.h"

#include <cmath>
#include <sstream>

#include "core/input_error.h"

namespace frlq {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

std::string Text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

bool StepMetricsOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(absolute_band) && absolute_band > 0.0)) {
    return Fail(error, "absolute_band = " + Text(absolute_band) +
                           "; expected a finite positive half-width in output units (the spec's settling "
                           "band; it has no default and must be set)");
  }
  if (!(relative_band > 0.0 && relative_band < 1.0)) {
    return Fail(error, "relative_band = " + Text(relative_band) + "; expected a value in (0, 1)");
  }
  if (!(rise_low > 0.0 && rise_low < rise_high && rise_high < 1.0)) {
    return Fail(error, "rise_low = " + Text(rise_low) + ", rise_high = " + Text(rise_high) +
                           "; expected 0 < rise_low < rise_high < 1");
  }
  return true;
}

const char* ToString(SettlingStatus status) {
  switch (status) {
    case SettlingStatus::kSettled:
      return "settled";
    case SettlingStatus::kNotSettledWithinHorizon:
      return "not_settled_within_horizon";
  }
  return "unknown";
}

// All metrics are computed on z = sign(x_ref) y against r = |x_ref|, which turns a negative step
// into a positive one; peak values are mapped back with the sign.
StepMetricsAccumulator::StepMetricsAccumulator(double target, const StepMetricsOptions& options)
    : target_(target), sign_(target > 0.0 ? 1.0 : -1.0), r_(std::abs(target)) {
  absolute_.band = options.absolute_band;
  relative_.band = options.relative_band * r_;
  rise_low_.level = options.rise_low * r_;
  rise_high_.level = options.rise_high * r_;
}

// Settling into |z - r| <= band (inside includes the boundary). With k the last sample outside
// the band, the settling time is where the straight line from sample k to sample k+1 (inside)
// crosses the band edge it left through. A sample exactly on the edge counts as inside, so a
// response that lands exactly on the edge at sample j settles at t[j]. Outside at the last
// sample: not settled.
std::optional<double> StepMetricsAccumulator::SettlingTime(const Band& b, double first_time) {
  if (b.awaiting_next) return std::nullopt;
  if (!b.any_outside) return first_time;
  const double edge = b.e0 > 0.0 ? b.band : -b.band;
  const double fraction = (b.e0 - edge) / (b.e0 - b.e1);
  return b.t0 + fraction * (b.t1 - b.t0);
}

StepMetrics StepMetricsAccumulator::Finish() const {
  if (count_ < 2) throw ContractError("StepMetricsAccumulator: need at least 2 samples");
  StepMetrics metrics;
  metrics.target = target_;
  metrics.final_value = last_y_;
  metrics.horizon_s = last_time_ - first_time_;
  metrics.peak_value = sign_ * peak_;
  metrics.peak_time_s = peak_time_;
  metrics.overshoot_fraction = std::max(0.0, (peak_ - r_) / r_);
  metrics.undershoot_fraction = std::max(0.0, -min_) / r_;
  metrics.steady_state_error = std::abs(last_y_ - target_);
  metrics.settling_time_absolute_s = SettlingTime(absolute_, first_time_);
  metrics.absolute_status = metrics.settling_time_absolute_s
                                ? SettlingStatus::kSettled
                                : SettlingStatus::kNotSettledWithinHorizon;
  metrics.settling_time_relative_s = SettlingTime(relative_, first_time_);
  metrics.relative_status = metrics.settling_time_relative_s
                                ? SettlingStatus::kSettled
                                : SettlingStatus::kNotSettledWithinHorizon;
  if (rise_low_.reached && rise_high_.reached) {
    metrics.rise_time_s = rise_high_.time - rise_low_.time;
  }
  metrics.peak_input = peak_input_;
  return metrics;
}

// Validation builds its messages only when a check fails (this runs in the tuning loop).
StepMetrics ComputeStepMetrics(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                               const Eigen::Ref<const Eigen::VectorXd>& y, double target,
                               const Eigen::Ref<const Eigen::VectorXd>& input,
                               const StepMetricsOptions& options) {
  if (std::string error; !options.IsValid(&error)) {
    throw ContractError("ComputeStepMetrics: invalid options: " + error);
  }
  const Eigen::Index N = time_s.size();
  if (N < 2) {
    throw ContractError("ComputeStepMetrics: need at least 2 samples, got " + std::to_string(N));
  }
  if (y.size() != N) {
    throw ContractError("ComputeStepMetrics: y has " + std::to_string(y.size()) +
                        " samples but time_s has " + std::to_string(N));
  }
  if (input.size() != 0 && input.size() != N) {
    throw ContractError("ComputeStepMetrics: input has " + std::to_string(input.size()) +
                        " samples; expected 0 (none) or " + std::to_string(N));
  }
  if (!(std::isfinite(target) && target != 0.0)) {
    throw ContractError("ComputeStepMetrics: target = " + Text(target) +
                        "; expected a finite nonzero value");
  }
  if (!(time_s.allFinite() && y.allFinite() && input.allFinite())) {
    throw ContractError("ComputeStepMetrics: non-finite time, response or input samples");
  }
  for (Eigen::Index k = 1; k < N; ++k) {
    if (!(time_s(k) > time_s(k - 1))) {
      throw ContractError("ComputeStepMetrics: time_s not strictly increasing at index " +
                          std::to_string(k));
    }
  }
  StepMetricsAccumulator accumulator(target, options);
  const bool has_input = input.size() != 0;
  for (Eigen::Index k = 0; k < N; ++k) accumulator.Add(time_s(k), y(k), has_input ? input(k) : 0.0);
  return accumulator.Finish();
}

double SteadyStateAmplitude(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                            const Eigen::Ref<const Eigen::VectorXd>& signal, double from_time_s) {
  Require(time_s.size() == signal.size(),
          "SteadyStateAmplitude: time_s has " + std::to_string(time_s.size()) +
              " samples but signal has " + std::to_string(signal.size()));
  double lo = 0.0, hi = 0.0;
  bool any = false;
  for (Eigen::Index k = 0; k < time_s.size(); ++k) {
    if (time_s(k) < from_time_s) continue;
    if (!any) {
      lo = hi = signal(k);
      any = true;
    } else {
      lo = std::min(lo, signal(k));
      hi = std::max(hi, signal(k));
    }
  }
  Require(any, "SteadyStateAmplitude: no samples at or after from_time_s = " + Text(from_time_s));
  Require(std::isfinite(lo) && std::isfinite(hi), "SteadyStateAmplitude: non-finite samples");
  return (hi - lo) / 2.0;
}

}  // namespace frlq
