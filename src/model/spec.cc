#include "model/spec.h"

#include <cmath>
#include <cstdio>

#include "core/result_directory.h"
#include "core/yaml_view.h"

namespace frlq {
namespace {

std::string Number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

}  // namespace

bool Spec::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_positive(travel_m)) return fail("travel_m = " + Number(travel_m) + ": must be > 0");
  if (!finite_positive(settling_time_s)) {
    return fail("settling_time_s = " + Number(settling_time_s) + ": must be > 0");
  }
  if (!finite_positive(settling_band_m) || settling_band_m >= travel_m) {
    return fail("settling_band_m = " + Number(settling_band_m) + ": must be > 0 and < travel_m (" +
                Number(travel_m) + ")");
  }
  if (!(overshoot_fraction_max >= 0.0 && overshoot_fraction_max < 1.0)) {
    return fail("overshoot_fraction_max = " + Number(overshoot_fraction_max) +
                ": must be in [0, 1) (a fraction, 0.05 = 5 %)");
  }
  if (!finite_positive(steady_state_error_max_m)) {
    return fail("steady_state_error_max_m = " + Number(steady_state_error_max_m) + ": must be > 0");
  }
  if (command_limit_v && !finite_positive(*command_limit_v)) {
    return fail("command_limit_v = " + Number(*command_limit_v) + ": must be > 0 or null");
  }
  if (!finite_positive(counts_per_metre)) {
    return fail("counts_per_metre = " + Number(counts_per_metre) + ": must be > 0");
  }
  return true;
}

Spec LoadSpecString(const std::string& text, const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  if (!root.IsMap()) root.Fail("a mapping of spec keys (travel_m, settling_time_s, ...)");
  root.CheckKeys({"description", "travel_m", "settling_time_s", "settling_band_m",
                  "overshoot_fraction_max", "steady_state_error_max_m", "command_limit_v",
                  "counts_per_metre"});
  Spec spec;
  spec.description = root.GetString("description", "");
  spec.travel_m = root.Required("travel_m").AsPositiveDouble();
  spec.settling_time_s = root.Required("settling_time_s").AsPositiveDouble();
  spec.settling_band_m = root.Required("settling_band_m").AsPositiveDouble();
  spec.overshoot_fraction_max = root.Required("overshoot_fraction_max").AsNonNegativeDouble();
  spec.steady_state_error_max_m = root.Required("steady_state_error_max_m").AsPositiveDouble();
  if (const auto limit = root.Optional("command_limit_v")) {
    spec.command_limit_v = limit->AsPositiveDouble();
  }
  spec.counts_per_metre = root.Required("counts_per_metre").AsPositiveDouble();
  std::string error;
  if (!spec.IsValid(&error)) {
    const std::string key = error.substr(0, error.find(' '));
    throw InputError(file_label, key, error, "a consistent specification", root.line());
  }
  return spec;
}

Spec LoadSpec(const std::string& path) { return LoadSpecString(ReadWholeFile(path), path); }

}  // namespace frlq
