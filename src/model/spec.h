// The performance specification of a positioning problem (problems/<name>/spec.yaml): the one
// source of truth for what "meets the spec" means. Every command (evaluate, tune, run, batch)
// judges a design against this; a config may only tighten a limit, explicitly, and its result
// says so.
//
//   description: ...                  # optional text
//   travel_m: 0.5                     # commanded step, m
//   settling_time_s: 0.5              # must settle within this time, s
//   settling_band_m: 3.0e-3           # half-width of the settling band, m
//   overshoot_fraction_max: 0.05      # 0.05 = 5 %
//   steady_state_error_max_m: 3.0e-3  # |y(end) - travel|, m
//   command_limit_v: 10               # optional |u| limit in command units (V); null = none
//   phase_margin_deg_min: 30          # optional minimum phase margin at the plant input, deg
//   gain_margin_db_min: 6             # optional minimum gain margin at the plant input, dB
//   counts_per_metre: 40000           # display unit: encoder counts per metre of travel
//   signals:                          # optional; the defaults are the generic names below
//     position_output: position_m     # plant output fed back as the position (m)
//     velocity_output: velocity_m_s   # plant output fed back as the velocity (m/s)
//     performance_output: position_m  # output judged (default: position_output)
//     command_input: command          # plant input the command drives
//   disturbances:                     # optional disturbance-rejection tests, by name
//     feedback:
//       signal: sinusoid              # the only kind so far
//       injection: position_measurement   # position_measurement | command
//       frequency_rad_s: 30
//       amplitude: 5000
//       units: counts                 # position_measurement: m | counts; command: command
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace frlq {

/// Where a disturbance test adds its signal to the loop.
enum class DisturbanceInjection {
  kPositionMeasurement,  ///< added to the fed-back position measurement
  kCommand,              ///< added to the command u (forward path)
};
const char* ToString(DisturbanceInjection injection);

/// One disturbance-rejection test of the problem: a sinusoid injected into the loop whose
/// steady-state response at the performance output is reported (and may be an objective).
struct DisturbanceTest {
  std::string name;                ///< key in spec.yaml ("feedback", "forward", ...)
  std::string signal = "sinusoid";  ///< kind of signal; only "sinusoid" is supported
  DisturbanceInjection injection = DisturbanceInjection::kPositionMeasurement;
  double frequency_rad_s = std::numeric_limits<double>::quiet_NaN();  ///< > 0
  double amplitude = std::numeric_limits<double>::quiet_NaN();        ///< > 0, in `units`
  /// "m" or "counts" (position_measurement), "command" (command units, V).
  std::string units;
};

/// Which plant signals close the loop (converted to control's FeedbackSignals).
struct ProblemSignals {
  std::string position_output = "position_m";
  std::string velocity_output = "velocity_m_s";
  std::string performance_output = "position_m";
  std::string command_input = "command";
};

struct Spec {
  // No numeric defaults: every problem states its own (NaN fails IsValid).
  /// Commanded step, m. > 0.
  double travel_m = std::numeric_limits<double>::quiet_NaN();
  /// Required settling time into the band, s. > 0.
  double settling_time_s = std::numeric_limits<double>::quiet_NaN();
  /// Settling band half-width, m. > 0 and < travel_m.
  double settling_band_m = std::numeric_limits<double>::quiet_NaN();
  /// Largest allowed overshoot as a fraction of travel_m. In [0, 1).
  double overshoot_fraction_max = std::numeric_limits<double>::quiet_NaN();
  /// Largest allowed |y(t_end) - travel_m|, m. > 0.
  double steady_state_error_max_m = std::numeric_limits<double>::quiet_NaN();
  /// Optional limit on |u| (command units, V at unit amplifier gain). > 0 when set.
  std::optional<double> command_limit_v;
  /// Optional minimum margins at the plant input (deg, dB). > 0 when set.
  std::optional<double> phase_margin_deg_min;
  std::optional<double> gain_margin_db_min;
  /// Display unit: encoder counts per metre. > 0.
  double counts_per_metre = std::numeric_limits<double>::quiet_NaN();
  ProblemSignals signals;
  /// Disturbance tests, in file order; at most one per injection point.
  std::vector<DisturbanceTest> disturbances;
  std::string description;

  /// The test injected at `injection`, or nullptr.
  const DisturbanceTest* FindDisturbance(DisturbanceInjection injection) const;
  /// Amplitude of a test in its signal's unit: m for a position-measurement test (counts
  /// converted with counts_per_metre), command units for a command test.
  double AmplitudeInSignalUnits(const DisturbanceTest& test) const;

  /// Names the field, its value and the violated constraint.
  bool IsValid(std::string* error) const;
};

/// Loads and validates a spec file; InputError naming file, key and value on any problem
/// (missing required key, unknown key, invalid value).
Spec LoadSpec(const std::string& path);
Spec LoadSpecString(const std::string& text, const std::string& file_label);

}  // namespace frlq
