// Benchmarks of the linear-systems hot paths: frequency response of a 13-state stiff model at 300
// frequencies, and 1500-step simulation of a 16-state discrete system (a 1.5 s step at 1 kHz, run
// thousands of times during tuning). Build in Release.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/simulation.h"
#include "linear/state_space.h"

namespace frlq {
namespace {

// A free-ish chain of `masses` bodies (inertias 1e-4..1e2, springs 1e6..1e9 N/m, light
// stiffness-proportional damping), plus optionally a first-order motor-current state driving the
// first body: the stiffness and scaling ranges of the IIBM belt-drive model.
StateSpace StiffChain(int masses, bool with_current_state) {
  const int n_mech = 2 * masses;
  const int n = n_mech + (with_current_state ? 1 : 0);
  Eigen::VectorXd m(masses), k(masses);
  for (int i = 0; i < masses; ++i) {
    m(i) = std::pow(10.0, 2.0 - 6.0 * i / std::max(1, masses - 1));
    k(i) = i == 0 ? 10.0 : std::pow(10.0, 6.0 + 3.0 * (i - 1) / std::max(1, masses - 2));
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(masses, masses);
  K(0, 0) += k(0);
  for (int i = 1; i < masses; ++i) {
    K(i - 1, i - 1) += k(i);
    K(i, i) += k(i);
    K(i - 1, i) -= k(i);
    K(i, i - 1) -= k(i);
  }
  const Eigen::MatrixXd Minv = m.cwiseInverse().asDiagonal();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A.block(0, masses, masses, masses).setIdentity();
  A.block(masses, 0, masses, masses) = -Minv * K;
  A.block(masses, masses, masses, masses) = -1e-6 * Minv * K;
  A(masses, masses) -= 5.0 / m(0);  // viscous friction on the first body
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, 1);
  if (with_current_state) {
    const double L = 2e-3, R = 1.5, kt = 0.05;
    A(n - 1, n - 1) = -R / L;
    A(n - 1, masses) = -kt / L;  // back EMF
    A(masses, n - 1) = kt / m(0);
    B(n - 1, 0) = 1.0 / L;
  } else {
    B(masses, 0) = 1.0 / m(0);
  }
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, n);
  C(0, masses - 1) = 1.0;
  return MakeStateSpace(A, B, C);
}

void BM_FrequencyResponse13States300Points(benchmark::State& state) {
  const StateSpace s = StiffChain(6, true);  // 13 states
  const Eigen::VectorXd omega = LogSpace(0.1, 1e5, 300);
  for (auto _ : state) {
    Eigen::VectorXcd h = FrequencyResponse(s, omega);
    benchmark::DoNotOptimize(h.data());
  }
  state.SetItemsProcessed(state.iterations() * omega.size());
}
BENCHMARK(BM_FrequencyResponse13States300Points)->Unit(benchmark::kMicrosecond);

void BM_FrequencyResponseEvaluateOnly13States300Points(benchmark::State& state) {
  const FrequencyResponseEvaluator evaluator(StiffChain(6, true));
  const Eigen::VectorXd omega = LogSpace(0.1, 1e5, 300);
  for (auto _ : state) {
    Eigen::VectorXcd h = evaluator.Evaluate(omega, 0, 0);
    benchmark::DoNotOptimize(h.data());
  }
  state.SetItemsProcessed(state.iterations() * omega.size());
}
BENCHMARK(BM_FrequencyResponseEvaluateOnly13States300Points)->Unit(benchmark::kMicrosecond);

void BM_SimulateDiscrete16States1500Steps(benchmark::State& state) {
  const StateSpace d = DiscretizeZeroOrderHold(StiffChain(8, false), 1e-3);  // 16 states
  const Eigen::MatrixXd u = Eigen::MatrixXd::Ones(1, 1501);
  for (auto _ : state) {
    SimulationResult r = SimulateInputSequence(d, u, 1e-3);
    benchmark::DoNotOptimize(r.outputs.data());
  }
  state.SetItemsProcessed(state.iterations() * u.cols());
}
BENCHMARK(BM_SimulateDiscrete16States1500Steps)->Unit(benchmark::kMicrosecond);

void BM_SimulateStepContinuous16States1500Steps(benchmark::State& state) {
  const StateSpace c = StiffChain(8, false);  // includes the ZOH discretization per call
  for (auto _ : state) {
    SimulationResult r = SimulateStep(c, 1.0, 1.5, 1e-3);
    benchmark::DoNotOptimize(r.outputs.data());
  }
}
BENCHMARK(BM_SimulateStepContinuous16States1500Steps)->Unit(benchmark::kMicrosecond);

void BM_DiscretizeZeroOrderHold16States(benchmark::State& state) {
  const StateSpace c = StiffChain(8, false);
  for (auto _ : state) {
    StateSpace d = DiscretizeZeroOrderHold(c, 1e-3);
    benchmark::DoNotOptimize(d.A.data());
  }
}
BENCHMARK(BM_DiscretizeZeroOrderHold16States)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace frlq

BENCHMARK_MAIN();
