// A simulated logged experiment: what a motion card records while it plays an excitation into a
// plant, open loop or with a PD loop closed, at the servo rate.
//
// The continuous plant (any StateSpace; from a problem's model with AssembleStateSpace) is
// discretised by zero-order hold at the sample rate (the card's DAC holds the command between
// samples). Per sample k, with e the excitation:
//   measured outputs  m_j[k] = Q_j(y_j[k] + n_j[k])     n_j white Gaussian (sd_j), Q_j rounding
//                                                        to a multiple of its quantization step
//   open loop         u[k] = e[k]
//   closed loop       u[k] = e[k] - Kp m_pos[k] - Kd m_vel[k]   (the excitation is added to the
//                     controller output; the PD of control/controller.h with reference 0)
//   command           u[k] clipped to +-command_limit (a DAC's range; counted as saturation),
//                     then rounded to command_quantization
//   plant             x[k+1] = Ad x[k] + Bd u[k], y[k] = C x[k] + D u[k]
// The closed loop's sampled state matrix must be stable (InputError-free: the caller checks
// ClosedLoopSpectralRadius first and reports its config key).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "linear/state_space.h"

namespace frlq::frf {

struct ExperimentOptions {
  double sample_rate_hz = 1000.0;  ///< > 0
  /// Plant input index driven by the command.
  Eigen::Index input = 0;
  /// Logged plant outputs (indices into the plant's outputs), in log-column order.
  std::vector<Eigen::Index> logged_outputs;
  /// Per logged output: sensor noise sd (output units, >= 0) and quantization step (0 = none).
  std::vector<double> noise_sd, quantization_step;
  bool closed_loop = false;
  /// Closed loop: which logged outputs (positions in logged_outputs) are the fed-back position
  /// and velocity, and the PD gains (command units per m and per m/s).
  int position_log_index = 0;
  int velocity_log_index = 1;
  double kp_per_m = 0.0;
  double kd_per_m_s = 0.0;
  /// |u| limit (command units); +infinity for none.
  double command_limit = std::numeric_limits<double>::infinity();
  double command_quantization = 0.0;  ///< >= 0; 0 = none
  std::uint64_t seed = 1;
  /// > 0: start in the periodic steady state of the noise-free linear loop for an excitation of
  /// this period (samples), x0 = (I - A^N)^-1 x_N(from rest), instead of at rest. Lightly damped
  /// modes (structure modes with damping ratios ~1e-3) ring for minutes after a start at rest;
  /// a real experiment waits for them (transient periods), a simulation need not. 0: at rest.
  int steady_state_period_samples = 0;
};

struct ExperimentLog {
  Eigen::VectorXd time_s;
  Eigen::VectorXd excitation;
  Eigen::VectorXd command;
  Eigen::MatrixXd outputs;  ///< samples x logged outputs (measured: noise and quantization)
  long saturated_samples = 0;
  double spectral_radius = 0.0;  ///< of the sampled (closed-loop) state matrix
};

/// Spectral radius of the sampled loop's state matrix (open loop: Ad). ContractError on bad
/// indices.
double ClosedLoopSpectralRadius(const StateSpace& plant, const ExperimentOptions& options);

/// Whether the sampled loop has a unique periodic steady state for period N (no eigenvalue of
/// A^N at 1 within 1e-9).
bool PeriodicSteadyStateExists(const StateSpace& plant, const ExperimentOptions& options, int N);

/// Runs the experiment on `plant` (continuous) with `excitation`. ContractError on bad indices
/// or sizes, or when the periodic steady state does not exist (I - A^N singular: a free
/// integrator in open loop; check PeriodicSteadyStateExists first).
ExperimentLog SimulateExperiment(const StateSpace& plant, const Eigen::VectorXd& excitation,
                                 const ExperimentOptions& options);

}  // namespace frlq::frf
