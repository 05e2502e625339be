#include "linear/simulation.h"

#include <cmath>
#include <limits>

#include "core/checked_conversion.h"
#include "core/count_limits.h"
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
  const Eigen::Index periods = CheckedInteger(std::floor(t_final_s / sample_time_s + 1e-9), 0,
                                              kMaxTimeSamples, "SimulateStep: periods");
  Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(system.num_inputs(), periods + 1);
  inputs.row(input).setConstant(amplitude);
  return SimulateInputSequence(system, inputs, sample_time_s, Eigen::VectorXd(), options);
}

namespace {

// Block length B (a power of two) minimizing the multiply-adds of the blocked propagation:
// B m² (right vectors) + ceil(N/B) p m² (left rows) + log2(B) m³ (squarings); the final L R
// product costs N p m whatever B is.
Eigen::Index ChooseBlockLength(Eigen::Index m, Eigen::Index p, Eigen::Index N) {
  Eigen::Index best = 1;
  double best_cost = std::numeric_limits<double>::infinity();
  const double m2 = static_cast<double>(m) * m;
  for (Eigen::Index B = 1, log2b = 0; B <= 1024; B *= 2, ++log2b) {
    const double blocks = static_cast<double>((N + B - 1) / B);
    const double cost = B * m2 + blocks * p * m2 + log2b * m2 * m;
    if (cost < best_cost) {
      best_cost = cost;
      best = B;
    }
    if (B >= N) break;
  }
  return best;
}

// The usual block lengths (32 or 64 for a 1.5 s horizon at 1 kHz): each output segment is a
// fixed-size (B × M)(M) product written straight into sample order, instead of one general
// GEMM (whose packing was a fifth of the propagation) and a reshuffle.
template <int M, int P, int B>
void FinishFixed(const Eigen::MatrixXd& right, const Eigen::MatrixXd& left, Eigen::Index blocks,
                 Eigen::Index p, Eigen::MatrixXd& outputs) {
  using Vector = Eigen::Matrix<double, M, 1>;
  using Segment = Eigen::Matrix<double, B, 1>;
  const Eigen::Matrix<double, B, M> right_t =
      Eigen::Map<const Eigen::Matrix<double, M, B>>(right.data()).transpose();
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index a = 0; a < blocks; ++a) {
      Eigen::Map<Segment>(outputs.col(i).data() + a * B).noalias() =
          right_t.lazyProduct(Eigen::Map<const Vector>(left.col(a * P + i).data()));
    }
  }
}

}  // namespace

void AutonomousOutputPropagator::Run(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                                     const Eigen::Ref<const Eigen::VectorXd>& w0,
                                     const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::Index N) {
  const Eigen::Index m = Phi.rows();
  if (Phi.cols() != m || w0.size() != m || C.cols() != m || C.rows() < 1 || N < 1) {
    throw ContractError("AutonomousOutputPropagator::Run: Phi " + std::to_string(Phi.rows()) +
                        "x" + std::to_string(Phi.cols()) + ", w0 " +
                        std::to_string(w0.size()) + ", C " + std::to_string(C.rows()) + "x" +
                        std::to_string(C.cols()) + ", N " + std::to_string(N) +
                        "; expected a square Phi, matching w0 and C columns, p >= 1, N >= 1");
  }
  const Eigen::Index p = C.rows();
  if (m <= 8 && p <= 2) return RunFixed<8, 2>(Phi, w0, C, N);
  if (m <= 16 && p <= 2) return RunFixed<16, 2>(Phi, w0, C, N);
  if (m <= 16 && p <= 4) return RunFixed<16, 4>(Phi, w0, C, N);
  if (m <= 32 && p <= 4) return RunFixed<32, 4>(Phi, w0, C, N);
  RunDynamic(Phi, w0, C, N);
}

// Zero padding to M states is exact: the padded states start at zero, stay zero and are not
// read by the outputs. Padded outputs are zero rows and are never returned.
template <int M, int P>
void AutonomousOutputPropagator::RunFixed(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                                          const Eigen::Ref<const Eigen::VectorXd>& w0,
                                          const Eigen::Ref<const Eigen::MatrixXd>& C,
                                          Eigen::Index N) {
  using Square = Eigen::Matrix<double, M, M>;
  using Vector = Eigen::Matrix<double, M, 1>;
  const Eigen::Index m = Phi.rows(), p = C.rows();
  const Eigen::Index B = ChooseBlockLength(M, P, N);
  const Eigen::Index blocks = (N + B - 1) / B;
  num_samples_ = N;

  Square phi = Square::Zero();
  phi.topLeftCorner(m, m) = Phi;
  right_.resize(M, B);
  Eigen::Map<Vector>(right_.col(0).data()).setZero();
  right_.col(0).head(m) = w0;
  // lazyProduct: the coefficient-based, fully unrolled kernels for these fixed sizes (the
  // default operator* dispatches 16-square products to the general GEMV/GEMM paths, whose
  // per-call setup cost more than the arithmetic: 6 % of an evaluation in gemv alone).
  for (Eigen::Index b = 1; b < B; ++b) {
    Eigen::Map<Vector>(right_.col(b).data()).noalias() =
        phi.lazyProduct(Eigen::Map<const Vector>(right_.col(b - 1).data()));
  }
  Square power = phi;
  for (Eigen::Index b = 1; b < B; b *= 2) {
    const Square squared = power.lazyProduct(power);
    power = squared;
  }
  // left_ column a·P + i = (C_i Phi^{aB})^T, so each update is a fixed-size mat-vec.
  left_.resize(M, blocks * P);
  const Square power_t = power.transpose();
  for (Eigen::Index i = 0; i < P; ++i) {
    auto first = Eigen::Map<Vector>(left_.col(i).data());
    first.setZero();
    if (i < p) first.head(m) = C.row(i).transpose();
  }
  for (Eigen::Index a = 1; a < blocks; ++a) {
    for (Eigen::Index i = 0; i < P; ++i) {
      Eigen::Map<Vector>(left_.col(a * P + i).data()).noalias() =
          power_t.lazyProduct(Eigen::Map<const Vector>(left_.col((a - 1) * P + i).data()));
    }
  }
  // outputs_(aB + b, i) = right_(:, b) · left_(:, aP + i).
  outputs_.resize(blocks * B, p);
  if (B == 32) return FinishFixed<M, P, 32>(right_, left_, blocks, p, outputs_);
  if (B == 64) return FinishFixed<M, P, 64>(right_, left_, blocks, p, outputs_);
  // Other block lengths: one (B × M)(M × blocks·P) product, then a reshuffle into sample order.
  scratch_.resize(B, blocks * P);
  scratch_.noalias() = right_.transpose() * left_;
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index a = 0; a < blocks; ++a) {
      outputs_.col(i).segment(a * B, B) = scratch_.col(a * P + i);
    }
  }
}

void AutonomousOutputPropagator::RunDynamic(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                                            const Eigen::Ref<const Eigen::VectorXd>& w0,
                                            const Eigen::Ref<const Eigen::MatrixXd>& C,
                                            Eigen::Index N) {
  const Eigen::Index m = Phi.rows(), p = C.rows();
  const Eigen::Index B = ChooseBlockLength(m, p, N);
  const Eigen::Index blocks = (N + B - 1) / B;
  num_samples_ = N;
  right_.resize(m, B);
  right_.col(0) = w0;
  for (Eigen::Index b = 1; b < B; ++b) right_.col(b).noalias() = Phi * right_.col(b - 1);
  power_ = Phi;
  for (Eigen::Index b = 1; b < B; b *= 2) {
    scratch_.noalias() = power_ * power_;
    power_.swap(scratch_);
  }
  left_.resize(m, blocks * p);
  left_.leftCols(p) = C.transpose();
  for (Eigen::Index a = 1; a < blocks; ++a) {
    left_.middleCols(a * p, p).noalias() = power_.transpose() * left_.middleCols((a - 1) * p, p);
  }
  scratch_.resize(B, blocks * p);
  scratch_.noalias() = right_.transpose() * left_;
  outputs_.resize(blocks * B, p);
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index a = 0; a < blocks; ++a) {
      outputs_.col(i).segment(a * B, B) = scratch_.col(a * p + i);
    }
  }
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
