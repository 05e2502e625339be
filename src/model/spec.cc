#include "model/spec.h"

#include <cmath>
#include <cstdio>

#include "core/input_file.h"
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

const char* ToString(DisturbanceInjection injection) {
  return injection == DisturbanceInjection::kCommand ? "command" : "position_measurement";
}

const DisturbanceTest* Spec::FindDisturbance(DisturbanceInjection injection) const {
  for (const DisturbanceTest& test : disturbances) {
    if (test.injection == injection) return &test;
  }
  return nullptr;
}

double Spec::AmplitudeInSignalUnits(const DisturbanceTest& test) const {
  return test.units == "counts" ? test.amplitude / counts_per_metre : test.amplitude;
}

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
  if (phase_margin_deg_min && !finite_positive(*phase_margin_deg_min)) {
    return fail("phase_margin_deg_min = " + Number(*phase_margin_deg_min) + ": must be > 0 or null");
  }
  if (gain_margin_db_min && !finite_positive(*gain_margin_db_min)) {
    return fail("gain_margin_db_min = " + Number(*gain_margin_db_min) + ": must be > 0 or null");
  }
  if (!finite_positive(counts_per_metre)) {
    return fail("counts_per_metre = " + Number(counts_per_metre) + ": must be > 0");
  }
  for (const auto* name : {&signals.position_output, &signals.velocity_output,
                           &signals.performance_output, &signals.command_input}) {
    if (name->empty()) return fail("signals: an empty signal name");
  }
  for (std::size_t i = 0; i < disturbances.size(); ++i) {
    const DisturbanceTest& d = disturbances[i];
    const std::string key = "disturbances." + d.name;
    if (d.signal != "sinusoid") return fail(key + ".signal = " + d.signal + ": must be sinusoid");
    if (!finite_positive(d.frequency_rad_s)) {
      return fail(key + ".frequency_rad_s = " + Number(d.frequency_rad_s) + ": must be > 0");
    }
    if (!finite_positive(d.amplitude)) {
      return fail(key + ".amplitude = " + Number(d.amplitude) + ": must be > 0");
    }
    const bool position = d.injection == DisturbanceInjection::kPositionMeasurement;
    if (position ? (d.units != "m" && d.units != "counts") : d.units != "command") {
      return fail(key + ".units = " + d.units + ": must be " +
                  (position ? "m or counts" : "command"));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (disturbances[j].injection == d.injection) {
        return fail(key + ".injection = " + ToString(d.injection) +
                    ": only one test per injection point (" + disturbances[j].name +
                    " has it already)");
      }
    }
  }
  return true;
}

Spec LoadSpecString(const std::string& text, const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  if (!root.IsMap()) root.Fail("a mapping of spec keys (travel_m, settling_time_s, ...)");
  root.CheckKeys({"description", "travel_m", "settling_time_s", "settling_band_m",
                  "overshoot_fraction_max", "steady_state_error_max_m", "command_limit_v",
                  "phase_margin_deg_min", "gain_margin_db_min", "counts_per_metre", "signals",
                  "disturbances"});
  Spec spec;
  spec.description = root.GetString("description", "");
  spec.travel_m = root.Required("travel_m").AsPositiveDouble();
  spec.settling_time_s = root.Required("settling_time_s").AsPositiveDouble();
  spec.settling_band_m = root.Required("settling_band_m").AsPositiveDouble();
  spec.overshoot_fraction_max = root.Required("overshoot_fraction_max").AsNonNegativeDouble();
  spec.steady_state_error_max_m = root.Required("steady_state_error_max_m").AsPositiveDouble();
  // An explicit null means "no limit", like an absent key.
  const auto optional_positive = [&root](const char* key) -> std::optional<double> {
    const auto node = root.Optional(key);
    if (!node || node->node().IsNull()) return std::nullopt;
    return node->AsPositiveDouble();
  };
  spec.command_limit_v = optional_positive("command_limit_v");
  spec.phase_margin_deg_min = optional_positive("phase_margin_deg_min");
  spec.gain_margin_db_min = optional_positive("gain_margin_db_min");
  spec.counts_per_metre = root.Required("counts_per_metre").AsPositiveDouble();
  if (const auto signals = root.Optional("signals")) {
    signals->CheckKeys({"position_output", "velocity_output", "performance_output",
                        "command_input"});
    ProblemSignals& s = spec.signals;
    s.position_output = signals->GetString("position_output", s.position_output);
    s.velocity_output = signals->GetString("velocity_output", s.velocity_output);
    s.performance_output = signals->GetString("performance_output", s.position_output);
    s.command_input = signals->GetString("command_input", s.command_input);
  }
  if (const auto disturbances = root.Optional("disturbances")) {
    for (const auto& [name, node] : disturbances->Entries()) {
      node.CheckKeys({"signal", "injection", "frequency_rad_s", "amplitude", "units"});
      DisturbanceTest test;
      test.name = name;
      test.signal = node.Required("signal").AsChoice({"sinusoid"});
      test.injection =
          node.Required("injection").AsChoice({"position_measurement", "command"}) == "command"
              ? DisturbanceInjection::kCommand
              : DisturbanceInjection::kPositionMeasurement;
      test.frequency_rad_s = node.Required("frequency_rad_s").AsPositiveDouble();
      test.amplitude = node.Required("amplitude").AsPositiveDouble();
      test.units = test.injection == DisturbanceInjection::kCommand
                       ? node.Required("units").AsChoice({"command"})
                       : node.Required("units").AsChoice({"m", "counts"});
      for (const DisturbanceTest& other : spec.disturbances) {
        if (other.injection == test.injection) {
          node.Required("injection").Fail("one test per injection point (" + other.name +
                                          " is injected there already)");
        }
      }
      spec.disturbances.push_back(test);
    }
  }
  std::string error;
  if (!spec.IsValid(&error)) {
    const std::string key = error.substr(0, error.find(' '));
    throw InputError(file_label, key, error, "a consistent specification", root.line());
  }
  return spec;
}

Spec LoadSpec(const std::string& path) {
  return LoadSpecString(ReadInputFile(path, InputFileKind::kConfig), path);
}

}  // namespace frlq
