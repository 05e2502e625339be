// Frequency-reshaped LQ (FRLQ) synthesis (Lee & Rutherford 1999, Section 4, eqs. 3-10).
//
//   FrlqSynthesis s = SynthesizeFrlq(design_model, MakeFirstOrderWeights(alpha, beta, r, q));
//   if (!s.ok()) { ... s.message ... }
//   // u = -K xa = -Kx x - Kz z - Ki ξ;  s.controller is the tracking controller (controller.h).
//
// The Riccati equation is solved in the general form (augmentation.h: Q, R, N) with
// ContinuousRiccatiSolver. Failure is an explicit status, never silent numbers: on any status
// other than kSuccess the gain/controller fields are empty.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "control/augmentation.h"
#include "control/frequency_weight.h"
#include "control/riccati.h"
#include "linear/state_space.h"

namespace frlq {

enum class FrlqStatus {
  kSuccess,
  kInvalidWeights,      ///< FrlqWeights::IsValid failed (message has the reason)
  kInvalidDesignModel,  ///< not a valid continuous SISO model with D = 0
  kRiccatiFailed,       ///< no stabilizing Riccati solution (message has the solver's reason)
  kUnstableClosedLoop,  ///< Riccati "succeeded" but the design-model loop is not stable enough
};
const char* ToString(FrlqStatus status);

struct FrlqSynthesisOptions {
  RiccatiOptions riccati;
  /// The augmented closed loop Aa - Ba K must have every pole with real part below
  /// -stability_margin_rad_s (rad/s). >= 0. Default 0 (strictly stable).
  double stability_margin_rad_s = 0.0;

  bool IsValid(std::string* error) const;
};

struct FrlqSynthesis {
  FrlqStatus status = FrlqStatus::kInvalidWeights;
  std::string message;
  FrlqWeights weights;
  AugmentedPlant augmented;
  RiccatiSolution riccati;  ///< X, K, closed-loop poles, residual (valid on success)
  /// 1×na gain, u = -K xa with xa = [x; z; ξ] (augmented coordinates).
  Eigen::MatrixXd K;
  Eigen::RowVectorXd Kx;  ///< 1×n, gain on the design-model states
  Eigen::RowVectorXd Kz;  ///< 1×nw, gain on the weight states (Realization() coordinates)
  Eigen::RowVectorXd Ki;  ///< 1×ni (0 or 1), gain on the integral state
  /// Poles of Aa - Ba K (the design-model loop including the weight states).
  Eigen::VectorXcd closed_loop_poles;
  /// Tracking controller, inputs [reference_m, position_m, velocity_m_s] (see controller.h).
  StateSpace controller;

  bool ok() const { return status == FrlqStatus::kSuccess; }
  /// One line: status, gains, slowest pole, residual.
  std::string BriefReport() const;
  /// Several lines: weights, K, poles, X, residuals.
  std::string FullReport() const;
};

/// Validates, augments, solves the Riccati equation and builds the controller. Never throws for
/// bad weights or Riccati failure (status instead); throws ContractError for invalid options.
FrlqSynthesis SynthesizeFrlq(const StateSpace& design_model, const FrlqWeights& weights,
                             const FrlqSynthesisOptions& options = {});

/// Gains in the paper's coordinates (eqs. 7 and 9) for a single first-order section, a 2-state
/// design model and no integral action. The paper inverts the filter,
///   u = (1/r)(α s + 1)/(β s + 1) e:   z' = -z/β + e,  u = c z + d e,
///   c = (1/r)(1/β - α/β²),  d = α/(r β),
/// and solves LQR for [z; x] with input e, cost ∫ e² + q y². Its optimal law is
///   e = -[Kz Kx Kv] [z; x]                      (the paper's eq. 9 gains),
/// which applied to the plant is u = -[Uz Ux Uv][z; x] with [Uz Ux Uv] = d [Kz Kx Kv] - [c 0 0].
struct PaperGains {
  double Kz = 0.0, Kx = 0.0, Kv = 0.0;  ///< gains on e (eq. 9)
  double Uz = 0.0, Ux = 0.0, Uv = 0.0;  ///< equivalent gains on u
  double c = 0.0, d = 0.0;              ///< inverse-filter output map u = c z + d e
  /// The paper's z in terms of the weight state of InputWeight::Realization(): z = scale · z_w.
  double z_scale = 0.0;
};
/// Converts a successful first-order synthesis to the paper's coordinates. Throws ContractError
/// if !synthesis.ok() or the structure is not the paper's (one first-order section, 2 states,
/// no integral action).
PaperGains PaperTable2Gains(const FrlqSynthesis& synthesis);

/// Solves the paper's eq. (7)-(10) directly (inverted filter, input e, R = 1, Q = blkdiag(0,
/// q C'C)) with the Riccati solver, independently of the general form. For tests and reports.
/// Same preconditions as PaperTable2Gains on the weights; throws std::runtime_error on Riccati
/// failure.
PaperGains SolvePaperEquation7(const StateSpace& design_model, const FrlqWeights& weights);

}  // namespace frlq
