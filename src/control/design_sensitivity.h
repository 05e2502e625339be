// Exact first derivatives of a design evaluation (design_evaluator.h) with respect to a handful
// of design parameters: the sampled step response and command, the steady-state amplitudes of
// the sinusoidal disturbance tests and the margins at the plant input.
//
//   DesignEvaluator evaluator(truth, design_model, spec, options);
//   DesignSensitivity s = EvaluateFrlqSensitivity(evaluator, weights, {d_alpha, d_q});
//   // s.value == evaluator.Evaluate(weights); s.d_position.col(j) = d y_k / d p_j, ...
//
// Chain: weights -> controller (frlq_sensitivity.h: Riccati sensitivity, one Lyapunov solve per
// parameter) -> sampled controller (ZOH: the derivative of the exponential from the block
// upper-triangular exponential expm([G dG; 0 G]) (Van Loan 1978); Tustin: differentiated
// formulas) -> closed-loop transition matrix F and output map O -> forward sensitivities of the
// step, w_{k+1} = F w_k, dw_{k+1} = F dw_k + dF w_k, y_k = O w_k, dy_k = O dw_k + dO w_k (the
// continuous-controller mode differentiates F = expm(F_c T) the same way).
//
// Disturbance amplitudes |h(e^{jωT})| A: d|h| = Re(conj(h) dh)/|h| with dh from the controller's
// response derivative at the disturbance frequency (analytic, no grid).
//
// Margins (phase margin at the gain crossover ω_c, |L(ω_c)| = 1; gain margin in dB at the phase
// crossover ω_p, arg L(ω_p) = -180°), by the implicit function theorem at the crossover the
// evaluation found:
//   dPM = (180/π) [Im(dL/L) + Im(L_ω/L) dω_c],   dω_c = -Re(dL/L) / Re(L_ω/L),
//   dGM = -(20/ln 10) [Re(dL/L) + Re(L_ω/L) dω_p], dω_p = -Im(dL/L) / Im(L_ω/L),
// with dL the exact parameter derivative of L = -(C_p P_p + C_v P_v) at fixed ω and L_ω the
// frequency derivative of the exact loop gain by a fourth-order central difference (relative
// step 1e-4; the plant's response has no analytic frequency derivative here). A margin is the
// minimum over crossovers: the derivative is that of the active crossover, a one-sided
// (generalized) derivative where two crossovers tie. Infinite margins (no crossover) get 0.
//
// Metrics that are maxima or crossings of the sampled response (overshoot = max y, peak |u|,
// settling envelope) have the derivative of their active sample (see design_sensitivity.cc for
// the precise rules); these are generalized derivatives at ties.
//
// Thread-safe like DesignEvaluator::Evaluate (no shared mutable state).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "control/design_evaluator.h"
#include "control/frlq_sensitivity.h"

namespace frlq {

struct DesignSensitivity {
  /// The evaluation itself (identical to DesignEvaluator::Evaluate / EvaluatePd).
  DesignEvaluation value;
  /// False when the value was not evaluated (synthesis failed, unstable) or the derivative does
  /// not exist (e.g. the Riccati closed loop is not Hurwitz); message says why.
  bool ok = false;
  std::string message;
  /// N×P: derivatives of the performance output y_k and the command u_k at every sample
  /// (N = the evaluation's samples, P = number of directions).
  Eigen::MatrixXd d_position, d_command;
  /// Size P (NaN when the test is not evaluated).
  Eigen::VectorXd d_position_disturbance_response_m, d_forward_disturbance_response_m;
  /// Size P (0 when the margin is infinite; NaN when margins were not computed).
  Eigen::VectorXd d_phase_margin_deg, d_gain_margin_db;
  /// Size P: of the metrics (generalized derivatives of the active sample, see the header).
  Eigen::VectorXd d_overshoot_fraction, d_peak_input, d_settling_envelope_m,
      d_steady_state_error;
};

/// Derivatives along FRLQ weight directions (frlq_sensitivity.h) at `weights`.
DesignSensitivity EvaluateFrlqSensitivity(const DesignEvaluator& evaluator,
                                          const FrlqWeights& weights,
                                          const std::vector<FrlqWeights>& directions);

/// Derivatives along PD gain directions (each PdGains holds dKp, dKd; not validated).
DesignSensitivity EvaluatePdSensitivity(const DesignEvaluator& evaluator, const PdGains& gains,
                                        const std::vector<PdGains>& directions);

/// Derivative of DiscretizeController(controller, rate_hz, method) along `tangent` of the
/// continuous controller.
StateSpaceTangent DiscretizeControllerTangent(const StateSpace& controller,
                                              const StateSpaceTangent& tangent, double rate_hz,
                                              ControllerDiscretization method);

}  // namespace frlq
