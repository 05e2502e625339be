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

/// Outputs of an autonomous discrete system, fast and exact:
///   w_{k+1} = Phi w_k,  y_k = C w_k,  k = 0 .. N-1,
/// the form every LTI loop driven by a constant input takes once the input is a state (a step
/// response). The samples are the same products as stepping w_k one by one, associated
/// differently (no approximation, no eigen-decomposition, so no conditioning requirement on
/// Phi): with k = aB + b (B a power of two chosen for the sizes),
///   y_{aB+b} = (C Phi^{aB}) (Phi^b w_0),
/// i.e. B matrix-vector products for R = [w_0 .. Phi^{B-1} w_0], log2(B) squarings for Phi^B,
/// N/B row updates L_{a+1} = L_a Phi^B of the p output rows, and one matrix product L R for all
/// samples. For m = 15 states and p = 2 outputs this is about a quarter of the multiply-adds of
/// stepping, and all of them in vectorizable blocks. Rounding differs from stepping by a few
/// (log2 B + N/B) eps times ||C|| max_k ||Phi^k|| ||w_0||.
///
/// Sizes up to 16 states and 4 outputs run fixed-size (zero-padded, which is exact) kernels;
/// larger ones dynamic. The workspace is reused: after the first call with given sizes, Run()
/// allocates nothing. Not thread-safe (one propagator per thread).
class AutonomousOutputPropagator {
 public:
  /// Phi m × m, w0 m, C p × m (p >= 1), N >= 1. Throws ContractError on inconsistent sizes.
  /// Afterwards output(i) holds y_{i,0..N-1}.
  void Run(const Eigen::Ref<const Eigen::MatrixXd>& Phi, const Eigen::Ref<const Eigen::VectorXd>& w0,
           const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Index N);
  /// Samples of output i (0 <= i < p) of the last Run().
  Eigen::Ref<const Eigen::VectorXd> output(Eigen::Index i) const {
    return outputs_.col(i).head(num_samples_);
  }

 private:
  template <int M, int P>
  void RunFixed(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                const Eigen::Ref<const Eigen::VectorXd>& w0,
                const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Index N);
  void RunDynamic(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                  const Eigen::Ref<const Eigen::VectorXd>& w0,
                  const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Index N);

  Eigen::Index num_samples_ = 0;
  Eigen::MatrixXd right_;    // m × B: Phi^b w0
  Eigen::MatrixXd left_;     // (N/B) × m per output, stacked: rows a of C_i Phi^{aB}
  Eigen::MatrixXd power_, scratch_;  // Phi^B and a squaring temporary (dynamic path)
  Eigen::MatrixXd outputs_;  // (ceil(N/B)·B) × p
};

/// Samples of amplitude·sin(omega t + phase) at t = k·T, k = 0..N-1.
Eigen::VectorXd SinusoidSamples(double amplitude, double omega_rad_s, double phase_rad,
                                double sample_time_s, Eigen::Index num_samples);

}  // namespace frlq
