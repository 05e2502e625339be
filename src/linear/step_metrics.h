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
// - Two bands: absolute (default 3.175 mm = 1/8 in, a typical axis spec) and relative (2 % of |x_ref|,
//   MATLAB's stepinfo convention).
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
#include <optional>
#include <string>

namespace frlq {

struct StepMetricsOptions {
  /// Half-width of the absolute settling band, in output units (m). > 0. Default 1/8 in.
  double absolute_band = 3.175e-3;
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

/// time_s and y have the same length N >= 2 with strictly increasing time; target != 0.
/// `input` (empty, or N samples) is the command sequence whose max |u| is reported.
/// Throws ContractError on inconsistent sizes or invalid options.
StepMetrics ComputeStepMetrics(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                               const Eigen::Ref<const Eigen::VectorXd>& y, double target,
                               const Eigen::Ref<const Eigen::VectorXd>& input = Eigen::VectorXd(),
                               const StepMetricsOptions& options = {});

/// Peak-to-peak / 2 amplitude of the signal over samples with time >= from_time_s (the
/// steady-state oscillation amplitude of a disturbance test).
double SteadyStateAmplitude(const Eigen::Ref<const Eigen::VectorXd>& time_s,
                            const Eigen::Ref<const Eigen::VectorXd>& signal, double from_time_s);

}  // namespace frlq
