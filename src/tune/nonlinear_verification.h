// Nonlinear verification of a design (the `nonlinear` section of the evaluate and tune configs):
// the step on a truth model through control/nonlinear_simulation.h with command saturation,
// Coulomb friction in a bearing and encoder quantization, the controller's weight states under
// the chosen anti-windup law, judged against the spec's step items.
//
//   nonlinear:
//     command_limit: spec          # |u| limit, command units: "spec" (the default) or a number
//     coulomb_friction_n: 20       # N, >= 0 (0 = none, the default)
//     friction_between: [slide, base]   # coordinates: moving part, part carrying the bearing
//     friction_smoothing_m_s: 1.0e-3        # tanh smoothing velocity, m/s, > 0
//     counts_per_metre: spec       # encoder quantization: "spec" (the default), a number, 0 = off
//     velocity: plant_output       # plant_output | encoder_difference
//     anti_windup: clamping        # none | clamping | back_calculation (default clamping)
//     substeps: 10                 # integration sub-steps per servo period, >= 1
//
// Friction acts through the mass matrix of the problem's network with the config's parameters
// (parameters_file, parameter_values), the same for every truth model of a sweep.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "control/anti_windup.h"
#include "control/closed_loop.h"
#include "control/controller.h"
#include "control/nonlinear_simulation.h"
#include "core/yaml_view.h"
#include "model/mechanical_network.h"
#include "model/spec.h"

namespace frlq {

struct NonlinearVerificationSettings {
  /// The config has a `nonlinear` section (nothing is simulated otherwise).
  bool enabled = false;
  /// |u| limit; unset = the spec's (none when the spec has none).
  std::optional<double> command_limit;
  /// Coulomb force, N. >= 0; 0 = no friction.
  double coulomb_friction_n = 0.0;
  /// Coordinates of the bearing: moving part, supporting part (required with friction).
  std::string friction_moving, friction_support;
  /// tanh smoothing velocity, m/s. > 0. Default 1 mm/s (control/nonlinear_simulation.h).
  double friction_smoothing_m_s = 1e-3;
  /// Encoder counts per metre; unset = the spec's; 0 = no quantization.
  std::optional<double> counts_per_metre;
  VelocityMeasurement velocity = VelocityMeasurement::kPlantOutput;
  /// Default clamping: with the command limit active it keeps the overshoot closest to the
  /// linear design's of the three laws on the shipped problem (docs/config_reference.md).
  AntiWindup anti_windup = AntiWindup::kClamping;
  /// Sub-steps per servo period. >= 1. Default 10.
  int substeps = 10;
};

/// Loads the `nonlinear` mapping (strict keys; InputError naming file, key and value).
NonlinearVerificationSettings LoadNonlinearVerificationSettings(const YamlView& node);

/// The nonlinear step of `continuous_controller` sampled at servo_rate_hz (servo_rate_hz <= 0:
/// sampled at 1/sample_time_s, the continuous-controller simulation rate) on `plant`, with the
/// settings; friction from `network` at `parameters` (empty = the network's nominal values).
/// Returns {"status": "spec_met" | "spec_not_met" | "failed", "message", "settings", "step",
/// "saturated_samples", "spec_check", "anti_windup_comparison": {law: {overshoot_fraction,
/// settling_time_absolute_s, spec_met}}}. Never throws for a numerical failure (status failed).
nlohmann::json VerifyNonlinear(const NonlinearVerificationSettings& settings,
                               const MechanicalNetwork& network, const Eigen::VectorXd& parameters,
                               const StateSpace& plant, const StateSpace& continuous_controller,
                               const Spec& spec, const FeedbackSignals& signals,
                               double servo_rate_hz, double sample_time_s,
                               ControllerDiscretization discretization, double horizon_s);

}  // namespace frlq
