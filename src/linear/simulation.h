// Time-domain simulation of linear systems.
//
// Continuous systems are simulated exactly under zero-order-hold inputs (inputs constant over
// each sample interval), by discretizing once with DiscretizeZeroOrderHold; this is exact for
// piecewise-constant inputs and stable for any stiffness.
#pragma once

#include <Eigen/Dense>
#include <functional>

#include "linear/state_space.h"

namespace frlq {

struct SimulationResult {
  Eigen::VectorXd time_s;   ///< N samples, time_s[0] = 0
  Eigen::MatrixXd inputs;   ///< m × N, the applied inputs
  Eigen::MatrixXd outputs;  ///< p × N
  Eigen::MatrixXd states;   ///< n × N (empty when not requested)
};

struct SimulationOptions {
  /// Record the state trajectory (costs n×N doubles).
  bool record_states = false;
};

/// Simulates `system` (continuous or discrete) for the input sequence `inputs` (m × N) sampled
/// every `sample_time_s` (must equal system.sample_time_s for a discrete system), starting from
/// x0 (zero when empty). Output k is y at time k·T, computed before the state update.
SimulationResult SimulateInputSequence(
    const StateSpace& system, const Eigen::Ref<const Eigen::MatrixXd>& inputs, double sample_time_s,
    const Eigen::Ref<const Eigen::VectorXd>& x0 = Eigen::VectorXd(),
    const SimulationOptions& options = {});

/// Step of size `amplitude` on input `input` (others zero), from t = 0 to t_final_s inclusive:
/// floor(t_final_s / sample_time_s + 1e-9) + 1 samples (the allowance absorbs rounding such as
/// 1.5 / 0.001 = 1499.9999999999998). Throws ContractError on a bad index, period or horizon.
SimulationResult SimulateStep(const StateSpace& system, double amplitude, double t_final_s,
                              double sample_time_s, Eigen::Index input = 0,
                              const SimulationOptions& options = {});

/// Samples of amplitude·sin(omega t + phase) at t = k·T, k = 0..N-1.
Eigen::VectorXd SinusoidSamples(double amplitude, double omega_rad_s, double phase_rad,
                                double sample_time_s, Eigen::Index num_samples);

}  // namespace frlq
