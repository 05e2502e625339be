// Nonlinear verification of a sampled-data loop: command saturation, Coulomb friction in the
// linear bearing, encoder quantization, zero-order hold at the servo rate.
//
//   plant (continuous, linear part)  x' = A x + B u_sat + g F_fric(x)
//   friction                          F_fric = F_c tanh(v_rel / v_s),  v_rel = h' x
//                                     (g = state derivative per newton of friction, acting
//                                     against v_rel on the carriage and with the reaction on
//                                     the beam; see MakeBearingFriction)
//   measurement at t_k = kT           y_p = round(counts_per_metre · c_p x)/counts_per_metre
//                                     y_v = c_v x (plant velocity output), or the backward
//                                     difference of the quantized position
//   controller (discrete, period T)   xc+ = Ac xc + Bc [r; y_p; y_v],  u = Cc xc + Dc [r; y_p; y_v]
//   actuator                          u_sat = clamp(u + d_u, -limit, limit), held over [t_k, t_k+1)
//   anti-windup (options.anti_windup, control/anti_windup.h) replaces the controller update
//   when the controller's own command u is beyond the limit: clamping holds xc, back-calculation
//   adds L (clamp(u) - u); the disturbance d_u is not the controller's and does not enter it
//
// DECISION, friction model: smooth (tanh) Coulomb friction, not stick-slip. It is a continuous
// right-hand side (no event detection, no switching between stuck and sliding sets), and for
// v_s much smaller than the carriage speeds it reproduces the sliding force and the steady-state
// error band of a stick-slip model; it cannot hold the carriage exactly at rest.
//
// DECISION, integration: each servo period is split into `substeps` sub-steps of h = T/substeps.
// Over a sub-step the linear part is integrated exactly (x+ = e^{Ah} x + Γ_u u + Γ_f F, the
// exponential integrator with the inputs held), which is exact and unconditionally stable for
// any stiffness, here belt modes up to ~2e4 rad/s: an explicit Runge-Kutta method would need
// h < 2.8/2e4 s, an implicit one would add damping to the lightly damped modes. Only the
// friction force is held over a sub-step (explicit in F); that is stable while
// h · κ · F_c / v_s < 2 with κ = h'g (the relative acceleration per newton); the options require
// < 1 (no sign-flipping of the held force), see NonlinearSimulationOptions::IsValid.
// With all effects off the loop reduces exactly (to rounding) to CloseLoop's sampled-data loop.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>

#include "control/anti_windup.h"
#include "control/closed_loop.h"
#include "linear/state_space.h"
#include "model/mechanical_network.h"

namespace frlq {

struct CoulombFriction {
  /// Coulomb force F_c, N. >= 0; 0 switches friction off.
  double force_n = 0.0;
  /// Smoothing velocity v_s of tanh(v_rel/v_s), m/s. > 0. Default 1 mm/s: far below the
  /// ~1-2 m/s peak carriage speed of a 0.5 s move, so the force is ±F_c almost everywhere.
  double smoothing_velocity_m_s = 1e-3;
  /// n: state derivative per newton of friction force (the force opposes v_rel).
  Eigen::VectorXd force_input;
  /// 1×n: v_rel = relative_velocity · x (m/s).
  Eigen::RowVectorXd relative_velocity;

  bool enabled() const { return force_n > 0.0; }
};

/// Friction between coordinates `moving` (the carriage) and `support` (the beam carrying the
/// bearing) of an assembled network at parameters p (empty = nominal): force F on `moving`
/// against v_rel = v_moving - v_support and -F on `support`, mapped through M^{-1} to the
/// velocity states. Throws InputError naming a missing coordinate.
CoulombFriction MakeBearingFriction(const MechanicalNetwork& network, const Eigen::VectorXd& p,
                                    const std::string& moving, const std::string& support,
                                    double force_n, double smoothing_velocity_m_s = 1e-3);

enum class VelocityMeasurement {
  kPlantOutput,        ///< the plant's velocity output (the linear path's assumption)
  kEncoderDifference,  ///< (y_p[k] - y_p[k-1]) / T of the quantized position (PMAC style)
};

struct NonlinearSimulationOptions {
  /// |u| limit in command units; +inf = no saturation. > 0.
  double command_limit = std::numeric_limits<double>::infinity();
  /// Encoder counts per metre for quantization; 0 = no quantization. >= 0.
  double counts_per_metre = 0.0;
  VelocityMeasurement velocity = VelocityMeasurement::kPlantOutput;
  CoulombFriction friction;
  /// Sub-steps per servo period. >= 1. Default 10 (h = 0.1 ms at 1 kHz).
  int substeps = 10;
  /// Simulated time, s. > 0.
  double horizon_s = 1.5;
  /// Anti-windup of the controller states when |u| > command_limit (control/anti_windup.h).
  /// Default none: the linear law with the command clipped.
  AntiWindup anti_windup = AntiWindup::kNone;
  /// L of kBackCalculation (BackCalculationGain), one entry per controller state; ignored
  /// otherwise.
  Eigen::VectorXd back_calculation_gain;

  /// Also checks the friction step condition h κ F_c / v_s < 1 for a plant with `num_states`
  /// states and sample period T (pass T = 0 to skip that check).
  bool IsValid(Eigen::Index num_states, double sample_time_s, std::string* error) const;
};

struct NonlinearSimulationResult {
  Eigen::VectorXd time_s;               ///< servo instants kT
  Eigen::VectorXd position_m;           ///< performance output at kT (unquantized)
  Eigen::VectorXd measured_position_m;  ///< what the controller saw (quantized)
  Eigen::VectorXd command;              ///< saturated command held over [kT, (k+1)T)
  Eigen::VectorXd friction_force_n;     ///< friction force at kT
  int saturated_samples = 0;            ///< samples where |u + d_u| exceeded the limit
};

/// Simulates the loop for a reference `reference_m` (constant from t = 0) and optional sampled
/// disturbances (each empty or of length N = floor(horizon/T) + 1): forward (added to u before
/// saturation) and position-feedback (added to the measured position before quantization).
/// `plant`: continuous, outputs named in `signals`; `controller`: discrete (its period is T).
/// Throws ContractError on invalid input.
NonlinearSimulationResult SimulateNonlinearLoop(
    const StateSpace& plant, const StateSpace& controller, const FeedbackSignals& signals,
    double reference_m, const NonlinearSimulationOptions& options,
    const Eigen::Ref<const Eigen::VectorXd>& forward_disturbance = Eigen::VectorXd(),
    const Eigen::Ref<const Eigen::VectorXd>& position_disturbance_m = Eigen::VectorXd());

}  // namespace frlq
