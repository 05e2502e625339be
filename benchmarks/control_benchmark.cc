// Google Benchmark targets for frlq::control.
//
// The FRLQ tuning loop solves a small CARE (n = 3 for the paper's first-order weight, up to about
// 8 for higher-order weights and two-mass models) thousands of times, so the cost per solve at
// these sizes is what matters. Run a Release build:
//   build-release/benchmarks/control_benchmark
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>

#include "control/riccati.h"

namespace {

struct Problem {
  Eigen::MatrixXd A, B, Q, R, N;
};

// The paper's augmented system (Lee & Rutherford 1999): design model A = [0 1; 0 -25], B = [0; 9],
// input weight r(beta s + 1)/(alpha s + 1) with alpha = 0.02, beta = 0.2, r = 1, q = 1000.
Problem FrlqPaperProblem() {
  const double alpha = 0.02, beta = 0.2, r = 1.0, q = 1000.0;
  const double d = r * beta / alpha, c = r * (1.0 - beta / alpha);
  Problem p;
  p.A = Eigen::MatrixXd::Zero(3, 3);
  p.A(0, 1) = 1.0;
  p.A(1, 1) = -25.0;
  p.A(2, 2) = -1.0 / alpha;
  p.B = Eigen::MatrixXd(3, 1);
  p.B << 0.0, 9.0, 1.0 / alpha;
  p.Q = Eigen::MatrixXd::Zero(3, 3);
  p.Q(0, 0) = q;
  p.Q(2, 2) = c * c;
  p.N = Eigen::MatrixXd::Zero(3, 1);
  p.N(2, 0) = c * d;
  p.R = Eigen::MatrixXd::Constant(1, 1, d * d);
  return p;
}

// Random well-conditioned problem with cross term (fixed seed).
Problem RandomProblem(int n, int m) {
  std::mt19937 generator(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int rows, int cols) {
    Eigen::MatrixXd M(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) M(i, j) = normal(generator);
    return M;
  };
  Problem p;
  p.A = random(n, n) / std::sqrt(double(n));
  p.B = random(n, m);
  const Eigen::MatrixXd C = random(n, n);
  p.R = Eigen::MatrixXd::Identity(m, m);
  p.N = 0.3 * random(n, m);
  p.Q = C.transpose() * C / n + 0.1 * Eigen::MatrixXd::Identity(n, n) + p.N * p.N.transpose();
  return p;
}

void Solve(benchmark::State& state, const Problem& p) {
  frlq::ContinuousRiccatiSolver solver;
  for (auto _ : state) {
    solver.compute(p.A, p.B, p.Q, p.R, p.N);
    benchmark::DoNotOptimize(solver.info());
  }
  if (solver.info() != frlq::RiccatiStatus::kSuccess) state.SkipWithError(solver.message().c_str());
  state.counters["refinement_steps"] = solver.solution().refinement_steps;
}

void BM_RiccatiFrlqPaper(benchmark::State& state) { Solve(state, FrlqPaperProblem()); }
BENCHMARK(BM_RiccatiFrlqPaper);

void BM_RiccatiRandom(benchmark::State& state) {
  Solve(state, RandomProblem(static_cast<int>(state.range(0)), 1));
}
BENCHMARK(BM_RiccatiRandom)->Arg(2)->Arg(3)->Arg(4)->Arg(6)->Arg(8);

}  // namespace

BENCHMARK_MAIN();
