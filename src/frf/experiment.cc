#include "frf/experiment.h"

#include <cmath>
#include <random>
#include <string>

#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq::frf {
namespace {

void Check(const StateSpace& plant, const ExperimentOptions& o) {
  Require(o.sample_rate_hz > 0.0 && std::isfinite(o.sample_rate_hz), "experiment: sample rate > 0");
  Require(o.input >= 0 && o.input < plant.num_inputs(), "experiment: input index out of range");
  Require(!o.logged_outputs.empty(), "experiment: no logged outputs");
  for (Eigen::Index j : o.logged_outputs) {
    Require(j >= 0 && j < plant.num_outputs(), "experiment: output index out of range");
  }
  const std::size_t n = o.logged_outputs.size();
  Require(o.noise_sd.size() == n && o.quantization_step.size() == n,
          "experiment: noise_sd / quantization_step need one entry per logged output");
  if (o.closed_loop) {
    Require(o.position_log_index >= 0 && o.position_log_index < static_cast<int>(n) &&
                o.velocity_log_index >= 0 && o.velocity_log_index < static_cast<int>(n),
            "experiment: feedback indices out of range");
  }
}

// Feedback row K (1 x n) of u = e - K x for the sampled loop (D of the fed-back outputs is zero
// for a strictly proper plant; a direct feedthrough would make the loop algebraic, refused).
Eigen::RowVectorXd FeedbackRow(const StateSpace& plant, const ExperimentOptions& o) {
  Eigen::RowVectorXd K = Eigen::RowVectorXd::Zero(plant.num_states());
  if (!o.closed_loop) return K;
  const Eigen::Index p = o.logged_outputs[o.position_log_index];
  const Eigen::Index v = o.logged_outputs[o.velocity_log_index];
  Require(plant.D(p, o.input) == 0.0 && plant.D(v, o.input) == 0.0,
          "experiment: fed-back outputs with direct feedthrough (algebraic loop)");
  K = o.kp_per_m * plant.C.row(p) + o.kd_per_m_s * plant.C.row(v);
  return K;
}

}  // namespace

namespace {
Eigen::MatrixXd LoopMatrix(const StateSpace& d, const StateSpace& plant, const ExperimentOptions& o) {
  return d.A - d.B.col(o.input) * FeedbackRow(plant, o);
}
Eigen::MatrixXd Power(Eigen::MatrixXd A, int N) {
  Eigen::MatrixXd result = Eigen::MatrixXd::Identity(A.rows(), A.cols());
  while (N > 0) {
    if (N & 1) result = result * A;
    A = A * A;
    N >>= 1;
  }
  return result;
}
}  // namespace

bool PeriodicSteadyStateExists(const StateSpace& plant, const ExperimentOptions& o, int N) {
  Check(plant, o);
  Require(N >= 1, "PeriodicSteadyStateExists: N >= 1");
  const StateSpace d = DiscretizeZeroOrderHold(plant, 1.0 / o.sample_rate_hz);
  const Eigen::MatrixXd AN = Power(LoopMatrix(d, plant, o), N);
  const Eigen::VectorXcd eig = AN.eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (std::abs(eig[i] - 1.0) < 1e-9) return false;
  }
  return true;
}

double ClosedLoopSpectralRadius(const StateSpace& plant, const ExperimentOptions& o) {
  Check(plant, o);
  const StateSpace d = DiscretizeZeroOrderHold(plant, 1.0 / o.sample_rate_hz);
  const Eigen::MatrixXd A = d.A - d.B.col(o.input) * FeedbackRow(plant, o);
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

ExperimentLog SimulateExperiment(const StateSpace& plant, const Eigen::VectorXd& excitation,
                                 const ExperimentOptions& o) {
  Check(plant, o);
  const StateSpace d = DiscretizeZeroOrderHold(plant, 1.0 / o.sample_rate_hz);
  const Eigen::Index N = excitation.size();
  const std::size_t L = o.logged_outputs.size();
  ExperimentLog log;
  log.spectral_radius = ClosedLoopSpectralRadius(plant, o);
  log.time_s.resize(N);
  log.excitation = excitation;
  log.command.resize(N);
  log.outputs.resize(N, static_cast<Eigen::Index>(L));
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal;
  // Rows of the logged outputs, so that each step is one small matrix-vector product.
  Eigen::MatrixXd C(L, plant.num_states());
  Eigen::VectorXd Du(L);
  for (std::size_t j = 0; j < L; ++j) {
    C.row(j) = d.C.row(o.logged_outputs[j]);
    Du[j] = d.D(o.logged_outputs[j], o.input);
  }
  const Eigen::VectorXd b = d.B.col(o.input);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(plant.num_states());
  if (o.steady_state_period_samples > 0) {
    const int P = o.steady_state_period_samples;
    Require(P <= N, "experiment: steady-state period longer than the excitation");
    Require(PeriodicSteadyStateExists(plant, o, P), "experiment: no periodic steady state (I - A^N singular)");
    const Eigen::MatrixXd A = LoopMatrix(d, plant, o);
    Eigen::VectorXd xN = Eigen::VectorXd::Zero(plant.num_states());
    for (int k = 0; k < P; ++k) xN = A * xN + b * excitation[k];
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(A.rows(), A.cols());
    x = (I - Power(A, P)).partialPivLu().solve(xN);
  }
  Eigen::VectorXd y(L), m(L);
  const auto quantize = [](double value, double step) {
    return step > 0.0 ? step * std::round(value / step) : value;
  };
  for (Eigen::Index k = 0; k < N; ++k) {
    log.time_s[k] = k / o.sample_rate_hz;
    y.noalias() = C * x;  // fed-back outputs have no feedthrough (checked)
    for (std::size_t j = 0; j < L; ++j) {
      m[j] = quantize(y[j] + (o.noise_sd[j] > 0.0 ? o.noise_sd[j] * normal(rng) : 0.0),
                      o.quantization_step[j]);
    }
    double u = excitation[k];
    if (o.closed_loop) u -= o.kp_per_m * m[o.position_log_index] + o.kd_per_m_s * m[o.velocity_log_index];
    if (std::abs(u) > o.command_limit) {
      u = std::copysign(o.command_limit, u);
      ++log.saturated_samples;
    }
    u = quantize(u, o.command_quantization);
    log.command[k] = u;
    // Outputs with feedthrough see this sample's command.
    for (std::size_t j = 0; j < L; ++j) {
      if (Du[j] != 0.0) {
        m[j] = quantize(y[j] + Du[j] * u + (o.noise_sd[j] > 0.0 ? o.noise_sd[j] * normal(rng) : 0.0),
                        o.quantization_step[j]);
      }
    }
    log.outputs.row(k) = m.transpose();
    x = d.A * x + b * u;
  }
  return log;
}

}  // namespace frlq::frf
