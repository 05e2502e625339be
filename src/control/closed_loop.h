// Feedback interconnection of a plant and a position/velocity controller.
//
//                 d_u (forward-path disturbance, added to the command)
//                  |
//   r --> [ C ] --(+)--> u --> [ P ] --+--> y_perf (performance output, e.g. carriage position)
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
#include <complex>
#include <string>
#include <vector>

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
  kStable,  ///< every pole strictly inside the stability region (with tolerance)
  /// Every pole the loop inputs can move AND the loop outputs can see is strictly stable; the
  /// only poles on the boundary (within the tolerance) belong to hidden modes, uncontrollable
  /// from every loop input or unobservable at every loop output, e.g. the free rigid-body
  /// position of a structure the loop neither pushes nor measures (a pole at s = 0 / z = 1).
  /// The responses to reference and disturbances are those of a stable loop; the hidden modes
  /// are listed in hidden_modes. String "stable_with_hidden_marginal_modes".
  kStableWithHiddenModes,
  kMarginallyStable,  ///< a pole the loop moves and sees within the tolerance of the boundary
  kUnstable,          ///< a pole outside (a hidden one too: rounding alone would excite it)
};
const char* ToString(LoopStability stability);

/// True for kStable and kStableWithHiddenModes: the loop's input-output responses (step,
/// disturbances, margins) are those of a stable system and may be evaluated.
bool IsInputOutputStable(LoopStability stability);

/// A closed-loop mode the loop cannot move or cannot see (reported when it lies on the
/// stability boundary).
struct HiddenMode {
  std::complex<double> pole;    ///< continuous (1/s) or discrete (z) pole
  bool uncontrollable = false;  ///< no loop input (reference or disturbance) excites it
  bool unobservable = false;    ///< no loop output (position, command, measurements) shows it
  /// Mode shape: unit-norm right eigenvector in the loop's state coordinates.
  Eigen::VectorXcd shape;
  /// "pole 0+0j (uncontrollable, unobservable), shape: +0.58 beam1_position_m, ...".
  std::string description;
};

struct ClosedLoopOptions {
  /// A continuous pole with |Re λ| <= tolerance·max(1, |λ|) (discrete: ||λ| - 1| <= tolerance)
  /// counts as marginal. Range [0, 1e-3]. Default 1e-9: well above the rounding error of the
  /// eigenvalues of the 16-state loop (~1e-13 relative), well below any physical damping.
  double stability_tolerance = 1e-9;
  /// Relative rank tolerance of the controllability/observability staircase that tells hidden
  /// modes apart when a pole is on or beyond the boundary: a new direction counts as reached
  /// (or seen) when its singular value exceeds hidden_mode_tolerance times the norm of the
  /// block it was projected from (loop input columns and output rows are first scaled to unit
  /// norm, so the units of the ports do not matter). Range (0, 1e-3]. Default 1e-8: a
  /// structurally hidden mode leaves ~1e-16 relative (rounding); a mode the loop does move has
  /// coupling many orders above 1e-8 of its block.
  double hidden_mode_tolerance = 1e-8;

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
  /// Marginal modes the loop cannot move or see (stability kStableWithHiddenModes), or the
  /// hidden unstable ones (kUnstable); empty when every pole is strictly stable.
  std::vector<HiddenMode> hidden_modes;
  Eigen::Index num_plant_states = 0;
  Eigen::Index num_controller_states = 0;

  /// Strictly stable, no hidden marginal modes.
  bool is_stable() const { return stability == LoopStability::kStable; }
  /// IsInputOutputStable(stability).
  bool is_input_output_stable() const { return IsInputOutputStable(stability); }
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

/// Classifies poles (continuous when sample_time_s == 0, else discrete). From the poles alone
/// it cannot tell hidden modes: the result is kStable, kMarginallyStable or kUnstable.
struct PoleClassification {
  LoopStability stability = LoopStability::kUnstable;
  /// Largest real part (continuous) or modulus (discrete) of the poles; for
  /// kStableWithHiddenModes, of the poles the loop moves and sees.
  double spectral_abscissa = 0.0;
  std::string message;
  std::vector<HiddenMode> hidden_modes;  ///< see ClosedLoop::hidden_modes
};
PoleClassification ClassifyPoles(const Eigen::Ref<const Eigen::VectorXcd>& poles,
                                 double sample_time_s, double tolerance);

/// Classifies a loop from its matrices (inputs = every exogenous input, outputs = every signal
/// of interest; continuous when loop.sample_time_s == 0, else discrete). When the poles alone
/// say stable this is ClassifyPoles. Otherwise the loop is split by an orthogonal Kalman
/// decomposition (controllability staircase on (A, B), then observability staircase on the
/// controllable part, options.hidden_mode_tolerance) into the part the inputs move and the
/// outputs see, whose poles decide kStable / kMarginallyStable / kUnstable, and hidden poles:
/// a hidden pole beyond the boundary makes the loop kUnstable; hidden poles on the boundary
/// with a stable visible part give kStableWithHiddenModes and are listed with their shapes
/// (components named by loop.state_names when present).
PoleClassification ClassifyLoop(const StateSpace& loop, const ClosedLoopOptions& options = {});
/// Same with the loop's poles (eigenvalues of loop.A) already computed.
PoleClassification ClassifyLoop(const StateSpace& loop,
                                const Eigen::Ref<const Eigen::VectorXcd>& poles,
                                const ClosedLoopOptions& options = {});

}  // namespace frlq
