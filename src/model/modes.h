// Modal analysis of an assembled network and the low-frequency (velocity) gain of a type-1 plant.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <utility>
#include <vector>

#include "linear/state_space.h"
#include "model/second_order_model.h"

namespace frlq {

enum class ModeKind {
  kRigidBody,    ///< pole at zero (|s| below ModeAnalysisOptions::zero_pole_tolerance_rad_s)
  kOscillatory,  ///< complex pair (reported once, positive imaginary part)
  kRealPole,     ///< real, non-zero pole (electrical, friction/mechanical time constant)
};
const char* ToString(ModeKind kind);

struct Mode {
  ModeKind kind = ModeKind::kRealPole;
  std::complex<double> pole;     ///< eigenvalue of A (rad/s)
  double frequency_rad_s = 0.0;  ///< natural frequency |pole|
  double frequency_hz = 0.0;     ///< |pole| / (2 pi)
  double damping_ratio = 1.0;    ///< -Re(pole)/|pole| (1 for real stable poles, 0 for zero)
  /// What moves: "structure: beam3 vs beam1, beam2", "drive: carriage vs motor, pulley2",
  /// "electrical (armature current)", "rigid body: motor, pulley2, carriage", ...
  std::string name;
  /// Share of the mode's energy per coordinate (kinetic energy 1/2 q'^H M q' for oscillatory
  /// and rigid modes; kinetic + magnetic for real poles, the current listed as
  /// current_state_name), largest first, shares summing to 1.
  std::vector<std::pair<std::string, double>> energy_shares;
};

struct ModeAnalysisOptions {
  /// Poles with |s| below this are rigid-body (zero) poles, rad/s. > 0. 1e-6 rad/s is far
  /// below any physical time constant of the shipped axis model (slowest ~0.3 rad/s) and far above the
  /// eigensolver's round-off for a zero pole of a balanced 13-state A (~1e-9 rad/s).
  double zero_pole_tolerance_rad_s = 1e-6;
  /// A coordinate appears in the mode name when its energy share is at least this. In (0, 1).
  double name_share_threshold = 0.1;
  bool IsValid(std::string* error) const;
};

struct ModeAnalysis {
  std::vector<Mode> modes;         ///< sorted by |pole|, rigid-body first
  std::string FullReport() const;  ///< a table: frequency rad/s, Hz, damping, name
};

/// Eigen-decomposes the state-space form of `model` (after diagonal balancing) and names each
/// mode by the coordinates carrying most of its energy. Groups of coordinates are taken from
/// `coordinate_groups` (same order as model.coordinate_names; empty strings or an empty vector
/// mean no group prefix).
ModeAnalysis AnalyzeModes(const SecondOrderModel<double>& model,
                          const std::vector<std::string>& coordinate_groups = {},
                          const ModeAnalysisOptions& options = {});

/// Eigen-decomposition of a general real matrix after Parlett-Reinsch diagonal balancing
/// (eigenvalues and right eigenvectors of the ORIGINAL matrix). Used because a belt-axis A spans
/// 1e-4..1e10 and an unbalanced QR loses the slow poles.
struct BalancedEigenDecomposition {
  Eigen::VectorXcd eigenvalues;
  Eigen::MatrixXcd eigenvectors;  ///< columns, unit 2-norm
};
BalancedEigenDecomposition EigenDecomposeBalanced(const Eigen::Ref<const Eigen::MatrixXd>& A);

enum class LowFrequencyGainStatus {
  kOk,            ///< semisimple zero poles; lim s->0 s G(s) computed
  kNoIntegrator,  ///< no pole at zero: velocity_constant is 0 and dc_gain = G(0)
  kDefective,     ///< Jordan block at zero (W'N singular): not a type-1 plant
};
const char* ToString(LowFrequencyGainStatus status);

struct LowFrequencyGain {
  LowFrequencyGainStatus status = LowFrequencyGainStatus::kOk;
  int num_zero_poles = 0;
  /// lim_{s->0} s G(s): output units per second per input unit (m/s per V for a belt axis
  /// carriage with unit amplifier gain). This is the velocity constant K_v (b/a for
  /// G(s) = b/(s(s + a))).
  double velocity_constant = 0.0;
  /// Fit of the low-frequency response to b/(s(s+a)) matching K_v = b/a and the first-order
  /// rolloff of s G(s) at low frequency: a (rad/s) and b (output units /s² per input unit).
  /// 0 when status != kOk.
  double equivalent_pole_rad_s = 0.0;
  double equivalent_gain = 0.0;
  double dc_gain = 0.0;  ///< G(0) when status == kNoIntegrator
  std::string message;
};

/// Low-frequency gain from input `input` to output `output` of a continuous system. A is
/// balanced first; zero poles are the eigenvalues with |s| < rank_tolerance * max|A_balanced|;
/// their right/left null spaces N, W come from the SVD of the balanced A, and
/// K_v = C N (W'N)^{-1} W' B. The equivalent pole a comes from the exact derivative of s G(s)
/// at 0 through the Drazin inverse (so that s G(s) ~ b/(s + a)). Never throws for a valid
/// system; the status says whether K_v is defined.
LowFrequencyGain ComputeLowFrequencyGain(const StateSpace& system, Eigen::Index output,
                                         Eigen::Index input = 0, double rank_tolerance = 1e-10);

}  // namespace frlq
