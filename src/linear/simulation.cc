#include "linear/simulation.h"

#include <cmath>

#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq {
namespace {

// Relative tolerance for "sample_time_s equals the system's period": periods come from
// configuration arithmetic (1/1000 vs 0.001), so exact equality would be too strict, while any
// real mismatch is far larger than this.
constexpr double kSampleTimeRelativeTolerance = 1e-9;

SimulationResult SimulateDiscrete(const StateSpace& discrete,
                                  const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                  const Eigen::Ref<const Eigen::VectorXd>& x0,
                                  const SimulationOptions& options) {
  const Eigen::Index n = discrete.num_states();
  const Eigen::Index p = discrete.num_outputs();
  const Eigen::Index N = inputs.cols();
  const double T = discrete.sample_time_s;
  SimulationResult result;
  result.time_s.resize(N);
  for (Eigen::Index k = 0; k < N; ++k) result.time_s(k) = static_cast<double>(k) * T;
  result.inputs = inputs;
  result.outputs.resize(p, N);
  if (options.record_states) result.states.resize(n, N);

  // Preallocated state storage: two columns used alternately as x[k] and x[k+1], so the loop
  // only writes matrix-vector products into existing memory (noalias avoids Eigen's temporary)
  // and never allocates.
  Eigen::MatrixXd x_buffer(n, 2);
  if (x0.size() == 0) {
    x_buffer.col(0).setZero();
  } else {
    x_buffer.col(0) = x0;
  }
  const Eigen::MatrixXd& A = discrete.A;
  const Eigen::MatrixXd& B = discrete.B;
  const Eigen::MatrixXd& C = discrete.C;
  const Eigen::MatrixXd& D = discrete.D;
  const bool has_feedthrough = !D.isZero(0.0);
  Eigen::Index current = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    const auto x = x_buffer.col(current);
    auto x_next = x_buffer.col(1 - current);
    const auto u = result.inputs.col(k);
    auto y = result.outputs.col(k);
    y.noalias() = C * x;
    if (has_feedthrough) y.noalias() += D * u;
    if (options.record_states) result.states.col(k) = x;
    x_next.noalias() = A * x;
    x_next.noalias() += B * u;
    current = 1 - current;
  }
  return result;
}

}  // namespace

SimulationResult SimulateInputSequence(const StateSpace& system,
                                       const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                       double sample_time_s,
                                       const Eigen::Ref<const Eigen::VectorXd>& x0,
                                       const SimulationOptions& options) {
  std::string error;
  Require(system.IsValid(&error), "SimulateInputSequence: invalid system: " + error);
  Require(inputs.rows() == system.num_inputs(),
          "SimulateInputSequence: inputs has " + std::to_string(inputs.rows()) +
              " rows; expected " + std::to_string(system.num_inputs()) + " (one per input)");
  Require(inputs.allFinite(), "SimulateInputSequence: inputs has non-finite entries");
  Require(x0.size() == 0 || x0.size() == system.num_states(),
          "SimulateInputSequence: x0 has " + std::to_string(x0.size()) +
              " entries; expected 0 or " + std::to_string(system.num_states()));
  Require(std::isfinite(sample_time_s) && sample_time_s > 0.0,
          "SimulateInputSequence: sample_time_s = " + std::to_string(sample_time_s) +
              "; expected a finite positive period");
  if (system.is_discrete()) {
    Require(std::abs(sample_time_s - system.sample_time_s) <=
                kSampleTimeRelativeTolerance * system.sample_time_s,
            "SimulateInputSequence: sample_time_s = " + std::to_string(sample_time_s) +
                " differs from the discrete system's period " +
                std::to_string(system.sample_time_s));
    return SimulateDiscrete(system, inputs, x0, options);
  }
  return SimulateDiscrete(DiscretizeZeroOrderHold(system, sample_time_s), inputs, x0, options);
}

SimulationResult SimulateStep(const StateSpace& system, double amplitude, double t_final_s,
                              double sample_time_s, Eigen::Index input,
                              const SimulationOptions& options) {
  Require(input >= 0 && input < system.num_inputs(), "SimulateStep: input index " +
                                                         std::to_string(input) + " outside [0, " +
                                                         std::to_string(system.num_inputs()) + ")");
  Require(std::isfinite(amplitude), "SimulateStep: amplitude not finite");
  Require(std::isfinite(sample_time_s) && sample_time_s > 0.0,
          "SimulateStep: sample_time_s = " + std::to_string(sample_time_s) +
              "; expected a finite positive period");
  Require(std::isfinite(t_final_s) && t_final_s >= 0.0,
          "SimulateStep: t_final_s = " + std::to_string(t_final_s) + "; expected >= 0");
  // Number of whole periods in the horizon; the small allowance makes 1.5 / 0.001 give 1500
  // periods although the quotient is 1499.9999999999998 in floating point.
  const auto periods = static_cast<Eigen::Index>(std::floor(t_final_s / sample_time_s + 1e-9));
  Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(system.num_inputs(), periods + 1);
  inputs.row(input).setConstant(amplitude);
  return SimulateInputSequence(system, inputs, sample_time_s, Eigen::VectorXd(), options);
}

Eigen::VectorXd SinusoidSamples(double amplitude, double omega_rad_s, double phase_rad,
                                double sample_time_s, Eigen::Index num_samples) {
  Require(num_samples >= 0, "SinusoidSamples: num_samples must be >= 0");
  Require(std::isfinite(sample_time_s) && sample_time_s > 0.0,
          "SinusoidSamples: sample_time_s must be finite and positive");
  Eigen::VectorXd samples(num_samples);
  for (Eigen::Index k = 0; k < num_samples; ++k) {
    samples(k) =
        amplitude * std::sin(omega_rad_s * static_cast<double>(k) * sample_time_s + phase_rad);
  }
  return samples;
}

}  // namespace frlq
