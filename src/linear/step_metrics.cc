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

// First time the (direction-normalised) response z reaches `level` from below, linearly
// interpolated between the sample before and the sample at which z >= level; t[0] when z[0] is
// already at or above the level; nullopt when never reached.
std::optional<double> FirstCrossingTime(const Eigen::Ref<const Eigen::VectorXd>& t,
                                        const Eigen::VectorXd& z, double level) {
  for (Eigen::Index k = 0; k < z.size(); ++k) {
    if (z(k) >= level) {
      if (k == 0) return t(0);
      const double fraction = (level - z(k - 1)) / (z(k) - z(k - 1));
      return t(k - 1) + fraction * (t(k) - t(k - 1));
    }
  }
  return std::nullopt;
}

// Settling into |z - r| <= band (inside includes the boundary). Let k be the last sample outside
// the band; the settling time is where the straight line from sample k to sample k+1 (inside)
// crosses the band edge it left through. A sample exactly on the edge counts as inside, so a
// response that lands exactly on the edge at sample j settles at t[j].
std::optional<double> SettlingTime(const Eigen::Ref<const Eigen::VectorXd>& t,
                                   const Eigen::VectorXd& z, double r, double band) {
  const Eigen::Index N = z.size();
  if (std::abs(z(N - 1) - r) > band) return std::nullopt;
  Eigen::Index last_outside = -1;
  for (Eigen::Index k = N - 1; k >= 0; --k) {
    if (std::abs(z(k) - r) > band) {
      last_outside = k;
      break;
    }
  }
  if (last_outside < 0) return t(0);
  const Eigen::Index k = last_outside;
  const double e0 = z(k) - r, e1 = z(k + 1) - r;
  const double edge = e0 > 0.0 ? band : -band;
  const double fraction = (e0 - edge) / (e0 - e1);
  return t(k) + fraction * (t(k + 1) - t(k));
}

}  // namespace

bool StepMetricsOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(absolute_band) && absolute_band > 0.0)) {
    return Fail(error, "absolute_band = " + Text(absolute_band) +
                           "; expected a finite positive half-width in output units");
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
StepMetrics ComputeStepMetrics(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                               const Eigen::Ref<const Eigen::VectorXd>& y, double target,
                               const Eigen::Ref<const Eigen::VectorXd>& input,
                               const StepMetricsOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "ComputeStepMetrics: invalid options: " + error);
  const Eigen::Index N = time_s.size();
  Require(N >= 2, "ComputeStepMetrics: need at least 2 samples, got " + std::to_string(N));
  Require(y.size() == N, "ComputeStepMetrics: y has " + std::to_string(y.size()) +
                             " samples but time_s has " + std::to_string(N));
  Require(input.size() == 0 || input.size() == N,
          "ComputeStepMetrics: input has " + std::to_string(input.size()) +
              " samples; expected 0 (none) or " + std::to_string(N));
  Require(std::isfinite(target) && target != 0.0,
          "ComputeStepMetrics: target = " + Text(target) + "; expected a finite nonzero value");
  Require(time_s.allFinite() && y.allFinite() && input.allFinite(),
          "ComputeStepMetrics: non-finite time, response or input samples");
  for (Eigen::Index k = 1; k < N; ++k) {
    Require(time_s(k) > time_s(k - 1),
            "ComputeStepMetrics: time_s not strictly increasing at index " + std::to_string(k));
  }

  const double sign = target > 0.0 ? 1.0 : -1.0;
  const double r = std::abs(target);
  const Eigen::VectorXd z = sign * y;

  StepMetrics metrics;
  metrics.target = target;
  metrics.final_value = y(N - 1);
  metrics.horizon_s = time_s(N - 1) - time_s(0);
  Eigen::Index peak_index = 0;
  const double peak = z.maxCoeff(&peak_index);  // first occurrence of the maximum
  metrics.peak_value = sign * peak;
  metrics.peak_time_s = time_s(peak_index);
  metrics.overshoot_fraction = std::max(0.0, (peak - r) / r);
  metrics.undershoot_fraction = std::max(0.0, -z.minCoeff()) / r;
  metrics.steady_state_error = std::abs(y(N - 1) - target);

  metrics.settling_time_absolute_s = SettlingTime(time_s, z, r, options.absolute_band);
  metrics.absolute_status = metrics.settling_time_absolute_s
                                ? SettlingStatus::kSettled
                                : SettlingStatus::kNotSettledWithinHorizon;
  metrics.settling_time_relative_s = SettlingTime(time_s, z, r, options.relative_band * r);
  metrics.relative_status = metrics.settling_time_relative_s
                                ? SettlingStatus::kSettled
                                : SettlingStatus::kNotSettledWithinHorizon;

  const std::optional<double> t_low = FirstCrossingTime(time_s, z, options.rise_low * r);
  const std::optional<double> t_high = FirstCrossingTime(time_s, z, options.rise_high * r);
  if (t_low && t_high) metrics.rise_time_s = *t_high - *t_low;

  metrics.peak_input = input.size() == 0 ? 0.0 : input.cwiseAbs().maxCoeff();
  return metrics;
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
