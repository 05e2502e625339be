// Step-response metrics measured against the commanded target.
//
// Conventions (decided, because the paper and tools differ):
// - Everything is relative to the commanded target x_ref, not to the simulated final value
//   (MATLAB's stepinfo uses the final value; a response that has not converged would then look
//   perfect).
// - Crossing times are linearly interpolated between samples.
// - Settling time is the last time the response is outside the band, i.e. the first time after
//   which it stays inside until the end of the horizon. If it is outside the band at the last
//   sample, the status is kNotSettledWithinHorizon and no time is reported.
// - Two bands: absolute (the spec's band in output units; it has no problem-neutral default and
//   must be set) and relative (2 % of |x_ref| by default, MATLAB's stepinfo convention).
// - Overshoot = max(0, (peak - x_ref)/x_ref) for a positive step (mirrored for a negative one).
// - Steady-state error = |y(t_end) - x_ref|, the value at the last sample of the horizon.
// - Rise time = time from 10 % to 90 % of x_ref (first crossings, interpolated).
// - The peak is the largest SAMPLE in the step direction (not interpolated: an interpolated
//   peak would report a value the response never showed at a sample).
// - A sample exactly on a band edge counts as inside the band; a response inside the band from
//   the first sample settles at time_s[0].
// - Undershoot is measured from zero (the initial value of a step from rest) against the step
//   direction, e.g. the initial dip of a non-minimum-phase response.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <optional>
#include <string>

namespace frlq {

struct StepMetricsOptions {
  /// Half-width of the absolute settling band, in output units (e.g. m). > 0. Must be set: it is
  /// the spec's band (a fact of the problem), so the default is NaN and IsValid refuses it.
  double absolute_band = std::numeric_limits<double>::quiet_NaN();
  /// Half-width of the relative band as a fraction of |x_ref|. In (0, 1). Default 2 %.
  double relative_band = 0.02;
  /// Rise-time levels as fractions of x_ref, 0 < low < high < 1.
  double rise_low = 0.1;
  double rise_high = 0.9;

  bool IsValid(std::string* error) const;
};

enum class SettlingStatus { kSettled, kNotSettledWithinHorizon };
const char* ToString(SettlingStatus status);

struct StepMetrics {
  double target = 0.0;       ///< commanded x_ref
  double final_value = 0.0;  ///< y at the last sample
  double peak_value = 0.0;   ///< extreme value in the step direction
  double peak_time_s = 0.0;
  double overshoot_fraction = 0.0;   ///< >= 0; 0.05 means 5 %
  double undershoot_fraction = 0.0;  ///< largest excursion against the step direction / |x_ref|
  double steady_state_error = 0.0;   ///< |y(t_end) - x_ref|, output units
  SettlingStatus absolute_status = SettlingStatus::kNotSettledWithinHorizon;
  std::optional<double> settling_time_absolute_s;  ///< set iff absolute_status == kSettled
  SettlingStatus relative_status = SettlingStatus::kNotSettledWithinHorizon;
  std::optional<double> settling_time_relative_s;  ///< set iff relative_status == kSettled
  std::optional<double> rise_time_s;               ///< unset when the 90 % level is never reached
  double peak_input = 0.0;  ///< max |u| over the horizon (0 when no input given)
  double horizon_s = 0.0;
};

/// Streaming form of ComputeStepMetrics: feed the samples one at a time (no storage, no
/// allocation, nothing thrown or built on the success path), then Finish(). Gives bit-for-bit
/// the metrics ComputeStepMetrics gives for the same samples (which is implemented with it).
///
///   StepMetricsAccumulator acc(target, options);   // target finite and != 0
///   for (k...) acc.Add(t_k, y_k, u_k);             // strictly increasing t, finite values
///   StepMetrics m = acc.Finish();                  // needs >= 2 samples
///
/// The caller guarantees the preconditions (ComputeStepMetrics checks them for you); Finish()
/// throws ContractError when fewer than 2 samples were added.
class StepMetricsAccumulator {
 public:
  StepMetricsAccumulator(double target, const StepMetricsOptions& options);
  /// Sample at time t_s: response y and command u (pass 0 when there is no command).
  void Add(double t_s, double y, double u) {
    const double z = sign_ * y;
    if (count_ == 0) {
      first_time_ = t_s;
      peak_ = min_ = z;
      peak_time_ = t_s;
    } else {
      if (z > peak_) {
        peak_ = z;
        peak_time_ = t_s;
      }
      if (z < min_) min_ = z;
    }
    Track(absolute_, t_s, z);
    Track(relative_, t_s, z);
    Cross(rise_low_, t_s, z);
    Cross(rise_high_, t_s, z);
    const double magnitude = u < 0.0 ? -u : u;
    if (magnitude > peak_input_) peak_input_ = magnitude;
    last_time_ = t_s;
    last_y_ = y;
    last_z_ = z;
    ++count_;
  }
  StepMetrics Finish() const;

 private:
  // Settling into |z - r| <= band: the last sample outside and the one after it.
  struct Band {
    double band = 0.0;
    bool any_outside = false;
    bool awaiting_next = false;  // the last sample seen was outside
    double t0 = 0.0, e0 = 0.0, t1 = 0.0, e1 = 0.0;
  };
  // First time z >= level, interpolated from the previous sample.
  struct Crossing {
    double level = 0.0;
    bool reached = false;
    double time = 0.0;
  };
  void Track(Band& b, double t, double z) const {
    const double e = z - r_;
    if ((e < 0.0 ? -e : e) > b.band) {
      b.any_outside = true;
      b.awaiting_next = true;
      b.t0 = t;
      b.e0 = e;
    } else if (b.awaiting_next) {
      b.awaiting_next = false;
      b.t1 = t;
      b.e1 = e;
    }
  }
  void Cross(Crossing& c, double t, double z) const {
    if (c.reached || z < c.level) return;
    c.reached = true;
    c.time = count_ == 0 ? t : last_time_ + (c.level - last_z_) / (z - last_z_) * (t - last_time_);
  }
  static std::optional<double> SettlingTime(const Band& b, double first_time);

  double target_ = 0.0, sign_ = 1.0, r_ = 0.0;
  long count_ = 0;
  double first_time_ = 0.0, last_time_ = 0.0, last_y_ = 0.0, last_z_ = 0.0;
  double peak_ = 0.0, peak_time_ = 0.0, min_ = 0.0, peak_input_ = 0.0;
  Band absolute_, relative_;
  Crossing rise_low_, rise_high_;
};

/// time_s and y have the same length N >= 2 with strictly increasing time; target != 0.
/// `input` (empty, or N samples) is the command sequence whose max |u| is reported. `options`
/// has no default: its absolute band is the spec's (StepMetricsOptions::absolute_band).
/// Throws ContractError on inconsistent sizes or invalid options.
StepMetrics ComputeStepMetrics(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                               const Eigen::Ref<const Eigen::VectorXd>& y, double target,
                               const Eigen::Ref<const Eigen::VectorXd>& input,
                               const StepMetricsOptions& options);

/// Peak-to-peak / 2 amplitude of the signal over samples with time >= from_time_s (the
/// steady-state oscillation amplitude of a disturbance test).
double SteadyStateAmplitude(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                            const Eigen::Ref<const Eigen::VectorXd>& signal, double from_time_s);

}  // namespace frlq
