// Stability margins of a SISO loop broken at the plant input.
//
// Loop gain (negative-feedback convention, loop broken at the command u):
//   L(jω) = -(C_p(jω) P_p(jω) + C_v(jω) P_v(jω))
// where C_p, C_v are the controller's responses from the position and velocity measurements to
// u and P_p, P_v the plant's from u to the measured position and velocity. The return
// difference is 1 + L, the input sensitivity S = 1/(1 + L), T = L/(1 + L).
// A discrete (sampled-data) controller is evaluated at z = e^{jωT} against the ZOH-discretized
// plant, on frequencies up to the Nyquist frequency π/T.
//
// Exactness (ComputeMarginsRefined, used by ComputeLoopMargins and the design evaluator): L is
// sampled on a log grid into which the frequencies of the lightly damped poles and zeros of the
// plant and of the closed loop are inserted (MarginGridWithModes), so that every narrow spike
// of |S| and every fast phase swing is sampled; then every gain and phase crossing is refined
// by a bracketed root search and every candidate peak of |S| and |S - 1/2| by a bracketed
// maximization, both on the exact L(ω), to a relative frequency tolerance of
// MarginOptions::refine_relative_tolerance (a peak also stops once the next step would change
// its value by less than rounding). The maximization takes safeguarded Newton steps on the
// exact dL/dω, d²L/dω² when the loop provides them (LoopGainFunction::has_derivatives, as
// PlantControllerLoopGain does; 1-3 evaluations a peak, the |S - 1/2| peak usually 1 from the |S| search's last point), else Brent's method (10-25). ComputeMarginsFromResponse is the grid-only
// version (crossings interpolated linearly in log ω, peaks = largest sample).
//
// Definitions:
// - Gain crossover: |L| = 1. Phase margin = 180° + ∠L there, wrapped to (-180°, 180°]; the
//   reported margin is the smallest over all crossovers.
// - Phase crossover: ∠L (unwrapped) = -180° + k·360°. Gain margin factor there = 1/|L|. The
//   upper gain margin is the smallest factor > 1 (how much the gain may grow), the lower gain
//   margin the largest factor < 1 (how much it may shrink, for conditionally stable loops);
//   infinity / 0 when there is no such crossing.
// - Disk margins (Seiler, Packard & Gahinet, "An introduction to disk margins", IEEE CSM 2020):
//   * symmetric (balanced, skew σ = 0) disk margin α = 1/max|S - 1/2| = 2/max|S - T|: the loop
//     tolerates any simultaneous gain and phase change f = (1 + δ/2)/(1 - δ/2), |δ| < α, i.e.
//     gains in [(2 - α)/(2 + α), (2 + α)/(2 - α)] and phases within ±2 atan(α/2);
//   * sensitivity disk (skew σ = 1) α_S = 1/max|S| (the classical "distance of L from -1"):
//     gains in [1/(1 + α_S), 1/(1 - α_S)] (upper bound infinite for α_S >= 1) and phases within
//     ±2 asin(α_S/2).
//   DECISION: the issue text mixes the two ("1/max|S| for the symmetric disk"); both are
//   reported, each with its own, correct gain/phase ranges.
// Margins are meaningful only for a loop that is closed-loop stable; the result carries the
// closed-loop stability given by the caller or computed from the loop.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "control/closed_loop.h"
#include "linear/block_diagonal_response.h"
#include "linear/state_space.h"

namespace frlq {

struct MarginOptions {
  /// Lowest grid frequency, rad/s. > 0. Default 1e-2: far below any crossover of the axis.
  double omega_min_rad_s = 1e-2;
  /// Highest grid frequency, rad/s. > omega_min. Default 1e5: above the belt modes (~2e4 rad/s).
  /// For a discrete loop the grid stops at 0.999 π/T.
  double omega_max_rad_s = 1e5;
  /// Number of log-spaced points. >= 16. Default 600 (~85 per decade over the default 7
  /// decades). With refinement the grid only has to bracket each crossing and peak: the
  /// frequencies of lightly damped poles and zeros are inserted, and everything else varies by
  /// a few degrees / percent between neighbours at this density. (The grid-only
  /// ComputeMarginsFromResponse needs thousands of points and still misses narrow spikes.)
  int num_points = 600;
  /// Relative frequency tolerance of the refinement of crossings and peaks. In [1e-15, 1e-3].
  /// Default 1e-10: margins and peaks then agree with the exact loop to ~1e-12 relative.
  double refine_relative_tolerance = 1e-10;
  /// Poles and zeros with damping ratio below this get their frequency (and ±ζ, ±2ζ relative
  /// neighbours) inserted into the grid. In [0, 1]. Default 0.3.
  double mode_damping_threshold = 0.3;

  bool IsValid(std::string* error) const;
};

struct LoopMargins {
  /// Whether the closed loop (that the margins describe) is stable; margins of an unstable loop
  /// are still computed but do not mean robustness.
  LoopStability closed_loop_stability = LoopStability::kUnstable;
  std::string message;

  /// Upper gain margin factor (> 1), +inf when no phase crossover has |L| < 1.
  double gain_margin = std::numeric_limits<double>::infinity();
  double gain_margin_db = std::numeric_limits<double>::infinity();
  /// Frequency of the upper-gain-margin phase crossover, rad/s (NaN when none).
  double phase_crossover_rad_s = std::numeric_limits<double>::quiet_NaN();
  /// Lower gain margin factor (< 1), 0 when no phase crossover has |L| > 1.
  double lower_gain_margin = 0.0;
  double lower_phase_crossover_rad_s = std::numeric_limits<double>::quiet_NaN();

  /// Smallest phase margin over the gain crossovers, degrees; +inf when |L| never crosses 1.
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double gain_crossover_rad_s = std::numeric_limits<double>::quiet_NaN();
  /// Delay margin of that crossover, s: phase margin (rad) / crossover frequency.
  double delay_margin_s = std::numeric_limits<double>::infinity();

  /// max |S| on the grid and where.
  double peak_sensitivity = 0.0;
  double peak_sensitivity_rad_s = std::numeric_limits<double>::quiet_NaN();
  /// Symmetric disk margin α = 1/max|S - 1/2| and its gain/phase ranges.
  double disk_margin = 0.0;
  double disk_gain_low = 1.0, disk_gain_high = 1.0;
  double disk_phase_deg = 0.0;
  /// Sensitivity disk margin α_S = 1/max|S| and its gain/phase ranges.
  double sensitivity_disk_margin = 0.0;
  double sensitivity_disk_gain_low = 1.0, sensitivity_disk_gain_high = 1.0;
  double sensitivity_disk_phase_deg = 0.0;

  /// One line for logs.
  std::string BriefReport() const;
};

/// Margins from samples of L at strictly increasing frequencies (size >= 2 each; ContractError
/// otherwise). `stability` is copied into the result (the samples alone cannot tell).
LoopMargins ComputeMarginsFromResponse(const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                       const Eigen::Ref<const Eigen::VectorXcd>& loop_gain,
                                       LoopStability stability);

/// L(ω) and its first and second derivatives with respect to ω (rad/s): dL/dω, d²L/dω².
struct LoopGainDerivatives {
  std::complex<double> value, first, second;
};

/// Exact loop gain L(ω) at the plant input, for the refinement of crossings and peaks.
class LoopGainFunction {
 public:
  virtual ~LoopGainFunction() = default;
  virtual std::complex<double> operator()(double omega_rad_s) const = 0;
  /// Whether WithDerivatives is available. Then the peaks of |S| and |S - 1/2| are refined by
  /// safeguarded Newton steps (1-3 evaluations a peak, up to ~7 from a poor bracket) instead of Brent's method (10-25).
  virtual bool has_derivatives() const { return false; }
  /// L, dL/dω and d²L/dω² at ω. Only called when has_derivatives(); the default throws
  /// ContractError.
  virtual LoopGainDerivatives WithDerivatives(double omega_rad_s) const;
};

/// Margins from samples of L on a grid (strictly increasing, positive; size >= 2) refined on
/// the exact loop `exact` (see the header comment). The grid should contain the lightly damped
/// frequencies (MarginGridWithModes). ContractError on bad sizes or options.
LoopMargins ComputeMarginsRefined(const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                  const Eigen::Ref<const Eigen::VectorXcd>& loop_gain,
                                  const LoopGainFunction& exact, LoopStability stability,
                                  const MarginOptions& options = {});

/// Frequencies to insert for lightly damped roots (poles or zeros; continuous s, or discrete z
/// mapped by s = log(z)/T when sample_time_s > 0): for each root with damping ratio ζ below
/// options.mode_damping_threshold and natural frequency ω in [lo, hi] of the grid, ω·(1 + kζ)
/// for k = -2..2 (clipped to the grid range). Unsorted, possibly empty.
std::vector<double> LightlyDampedFrequencies(const Eigen::Ref<const Eigen::VectorXcd>& roots,
                                             double sample_time_s, double lo, double hi,
                                             const MarginOptions& options = {});

/// Sorted union of `grid` and `extra` (extra values within 1e-12 relative of a grid point are
/// dropped).
Eigen::VectorXd MarginGridWithModes(const Eigen::Ref<const Eigen::VectorXd>& grid,
                                    const std::vector<double>& extra);

/// The frequency grid that ComputeLoopMargins uses for a loop at sample time T (0: continuous).
Eigen::VectorXd MarginFrequencyGrid(const MarginOptions& options, double sample_time_s);

/// L(jω) of plant (continuous; ZOH-discretized at the controller's period if the controller is
/// discrete) and controller [reference, position, velocity] -> u, on the grid.
Eigen::VectorXcd LoopGainAtPlantInput(const StateSpace& plant, const StateSpace& controller,
                                      const FeedbackSignals& signals,
                                      const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s);

/// Responses C_p, C_v (position and velocity measurement -> u) of a controller [r, y_p, y_v] -> u
/// at any frequency (s = jω, or z = e^{jωT} when discrete), O(n_c) after one eigen-decomposition
/// in the constructor. Keeps a pointer to `controller`, which must outlive it. ContractError
/// when the controller is not 3 inputs -> 1 output.
class ControllerFrequencyResponse {
 public:
  explicit ControllerFrequencyResponse(const StateSpace& controller);
  std::array<std::complex<double>, 2> Evaluate(double omega_rad_s) const;
  /// At an arbitrary complex point s (or z for a discrete controller).
  std::array<std::complex<double>, 2> EvaluateAt(std::complex<double> point) const;
  /// C_p, C_v at the point with their first and second derivatives with respect to it (d/ds or
  /// d/dz): [0 = C_p, 1 = C_v][value, first, second].
  std::array<std::array<std::complex<double>, 3>, 2> EvaluateWithDerivativesAt(
      std::complex<double> point) const;
  /// 0 for a continuous controller, else its sample time.
  double sample_time_s() const { return sample_time_s_; }

 private:
  const StateSpace* controller_ = nullptr;
  Eigen::Index nc_ = 0;
  double sample_time_s_ = 0.0;
  std::complex<double> dp_, dv_;
  bool modal_ = false;
  Eigen::VectorXcd lambda_, left_;
  Eigen::MatrixXcd right_;
};

/// L(ω) = -(C_p(ω) P_p(ω) + C_v(ω) P_v(ω)) of a plant in block-diagonal form whose outputs 0 and
/// 1 are the measured position and velocity, closed by a controller; exact at every frequency
/// (what margin refinement probes). Keeps references to both, which must outlive it.
class PlantControllerLoopGain : public LoopGainFunction {
 public:
  PlantControllerLoopGain(const BlockDiagonalFrequencyResponse& plant,
                          const ControllerFrequencyResponse& controller)
      : plant_(plant), controller_(controller) {}
  std::complex<double> operator()(double omega) const override;
  bool has_derivatives() const override { return true; }
  LoopGainDerivatives WithDerivatives(double omega) const override;

 private:
  const BlockDiagonalFrequencyResponse& plant_;
  const ControllerFrequencyResponse& controller_;
};

/// L(jω) from the plant's responses P_p, P_v (u -> measured position, velocity) at omega_rad_s
/// (already at e^{jωT} for a discrete controller) and the controller [r, y_p, y_v] -> u, which
/// is evaluated here (at s = jω, or z = e^{jωT} when discrete). Cost O(n_c) per frequency after
/// one eigen-decomposition of the controller (falls back to a solve per frequency when the
/// controller's A is not safely diagonalizable). Thread-safe, no shared state.
Eigen::VectorXcd LoopGainFromPlantResponse(const StateSpace& controller,
                                           const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                           const Eigen::Ref<const Eigen::VectorXcd>& Pp,
                                           const Eigen::Ref<const Eigen::VectorXcd>& Pv);

/// Margins at the plant input (builds the closed loop too, for its stability), exact: the grid
/// with the lightly damped plant, plant-zero and closed-loop frequencies, refined on the exact
/// loop (ComputeMarginsRefined).
LoopMargins ComputeLoopMargins(const StateSpace& plant, const StateSpace& controller,
                               const FeedbackSignals& signals = {},
                               const MarginOptions& options = {});

}  // namespace frlq
