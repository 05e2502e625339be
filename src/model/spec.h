// The performance specification of a positioning problem (problems/<name>/spec.yaml).
//
//   travel_m: 0.5588                  # commanded step (22 in)
//   settling_time_s: 0.5              # must settle within this time
//   settling_band_m: 3.175e-3         # half-width of the settling band (1/8 in)
//   overshoot_fraction_max: 0.05      # 5 %
//   steady_state_error_max_m: 3.175e-3
//   command_limit_v: null             # optional |u| limit in command units; null = none
//   counts_per_metre: 35790.98        # encoder counts per metre of carriage travel
//   description: ...                  # optional
#pragma once

#include <optional>
#include <string>

namespace frlq {

struct Spec {
  /// Commanded step, m. > 0.
  double travel_m = 0.5588;
  /// Required settling time into the band, s. > 0.
  double settling_time_s = 0.5;
  /// Settling band half-width, m. > 0 and < travel_m.
  double settling_band_m = 3.175e-3;
  /// Largest allowed overshoot as a fraction of travel_m. In [0, 1).
  double overshoot_fraction_max = 0.05;
  /// Largest allowed |y(t_end) - travel_m|, m. > 0.
  double steady_state_error_max_m = 3.175e-3;
  /// Optional limit on |u| (command units, V at unit amplifier gain). > 0 when set.
  std::optional<double> command_limit_v;
  /// Encoder resolution, counts per metre. > 0. 20000 counts ~ 0.5588 m in the paper.
  double counts_per_metre = 20000.0 / 0.5588;
  std::string description;

  /// Names the field, its value and the violated constraint.
  bool IsValid(std::string* error) const;
};

/// Loads and validates a spec file; InputError naming file, key and value on any problem
/// (missing required key, unknown key, invalid value).
Spec LoadSpec(const std::string& path);
Spec LoadSpecString(const std::string& text, const std::string& file_label);

}  // namespace frlq
