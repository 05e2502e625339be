// Feedback interconnection of a plant and a position/velocity controller.
//
//                 d_u (forward-path disturbance, added to the command)
//                  |
//   r --> [ C ] --(+)--> u --> [ P ] --+--> y_perf (performance output, e.g. the carriage position)
//          ^  ^                        |
//          |  +-- y_v + d_v <----------+  velocity measurement
//          +----- y_p + d_p <----------+  position measurement (+ position-feedback disturbance)
//
// Plant P: continuous StateSpace with a command input (chosen by name or index 0) and named
// outputs for the measured position, the measured velocity and the performance output.
// Controller C: StateSpace with inputs [reference, position, velocity] and one output [u]
// (the convention of control/controller.h), continuous or discrete.
//
// - Continuous controller: the continuous closed loop.
// - Discrete controller (sample period T > 0): the sampled-data loop. The plant is discretized by
//   exact zero-order hold at T (the command is held by the DAC between servo interrupts, and the
//   measurements are sampled at the interrupt), the controller runs at T; the closed loop is the
//   discrete system at T. Its outputs at t = kT equal the continuous plant's outputs at those
//   instants exactly (no approximation besides the ZOH assumption on u and the disturbances).
//
// Closed-loop inputs:  [reference, forward_disturbance, position_disturbance,
//                       velocity_disturbance]   (units: m, command units, m, m/s)
// Closed-loop outputs: [position (performance output), command (u), measured_position
//                       (y_p + d_p), velocity (y_v)]
// Closed-loop state:   [plant states, controller states].
#pragma once

#include <Eigen/Dense>
#include <string>

#include "linear/state_space.h"

namespace frlq {

/// Indices of the closed-loop inputs and outputs (see header comment).
struct ClosedLoopPorts {
  static constexpr Eigen::Index kReference = 0;
  static constexpr Eigen::Index kForwardDisturbance = 1;
  static constexpr Eigen::Index kPositionDisturbance = 2;
  static constexpr Eigen::Index kVelocityDisturbance = 3;

  static constexpr Eigen::Index kPosition = 0;
  static constexpr Eigen::Index kCommand = 1;
  static constexpr Eigen::Index kMeasuredPosition = 2;
  static constexpr Eigen::Index kVelocity = 3;
};

/// Which plant signals close the loop. Names must exist in the plant (InputError-free: a
/// missing name is a ContractError listing the available names via StateSpace::OutputIndex).
/// The defaults name no problem: an empty name means the conventional output layout [position,
/// velocity, ...] (the layout of MakeMeasuredDesignPlant and of second-order test plants). A
/// problem names its signals in spec.yaml (`signals`), see FeedbackSignalsOf in
/// control/problem_settings.h.
struct FeedbackSignals {
  /// Plant output fed back as the position measurement (m); empty = output 0.
  std::string position_output;
  /// Plant output fed back as the velocity measurement (m/s); empty = output 1.
  std::string velocity_output;
  /// Plant output whose response is evaluated (step metrics, disturbance amplitude); empty =
  /// the position output.
  std::string performance_output;
  /// Plant input driven by the command; empty = input 0 (for models with unnamed inputs).
  std::string command_input = "command";

  bool IsValid(std::string* error) const;
};

/// Stability of the closed loop, decided from its poles.
enum class LoopStability {
  kStable,            ///< every pole strictly inside the stability region (with tolerance)
  kMarginallyStable,  ///< a pole within the tolerance of the imaginary axis / unit circle
  kUnstable,          ///< a pole outside
};
const char* ToString(LoopStability stability);

struct ClosedLoopOptions {
  /// A continuous pole with |Re λ| <= tolerance·max(1, |λ|) (discrete: ||λ| - 1| <= tolerance)
  /// counts as marginal. Range [0, 1e-3]. Default 1e-9: well above the rounding error of the
  /// eigenvalues of the 16-state loop (~1e-13 relative), well below any physical damping.
  double stability_tolerance = 1e-9;

  bool IsValid(std::string* error) const;
};

struct ClosedLoop {
  /// Continuous (continuous controller) or discrete at the controller's period. Ports as in
  /// ClosedLoopPorts; input/output names "reference", "forward_disturbance",
  /// "position_disturbance", "velocity_disturbance" / "position", "command",
  /// "measured_position", "velocity".
  StateSpace system;
  Eigen::VectorXcd poles;
  LoopStability stability = LoopStability::kUnstable;
  /// Largest real part (continuous) or largest modulus (discrete) of the poles.
  double spectral_abscissa = 0.0;
  /// "stable: ..." or which pole violates stability.
  std::string message;
  Eigen::Index num_plant_states = 0;
  Eigen::Index num_controller_states = 0;

  bool is_stable() const { return stability == LoopStability::kStable; }
};

/// Plant-side signals resolved to indices (for code that builds loops repeatedly).
struct PlantPorts {
  Eigen::Index command_input = 0;
  Eigen::Index position_output = 0;
  Eigen::Index velocity_output = 0;
  Eigen::Index performance_output = 0;
};
/// Resolves the names; throws ContractError naming the missing signal and the available ones.
PlantPorts ResolvePlantPorts(const StateSpace& plant, const FeedbackSignals& signals);

/// Builds the closed loop. Requirements (ContractError otherwise): plant valid and continuous;
/// the plant's measured outputs have no feedthrough from the command (D = 0 there, so the loop
/// has no algebraic loop); controller valid with 3 inputs and 1 output. A discrete controller
/// makes the sampled-data loop (plant ZOH-discretized at its period).
ClosedLoop CloseLoop(const StateSpace& plant, const StateSpace& controller,
                     const FeedbackSignals& signals = {}, const ClosedLoopOptions& options = {});

/// Same, with the plant already discretized at the controller's period (discrete controller)
/// or continuous (continuous controller): lets callers reuse one plant discretization.
ClosedLoop CloseLoopWithPlant(const StateSpace& plant_at_controller_rate,
                              const StateSpace& controller, const PlantPorts& ports,
                              const ClosedLoopOptions& options = {});

/// Classifies poles (continuous when sample_time_s == 0, else discrete).
struct PoleClassification {
  LoopStability stability = LoopStability::kUnstable;
  double spectral_abscissa = 0.0;
  std::string message;
};
PoleClassification ClassifyPoles(const Eigen::Ref<const Eigen::VectorXcd>& poles,
                                 double sample_time_s, double tolerance);

}  // namespace frlq
