// Cost of one gradient set (objective gradient + constraint Jacobian) of a tuning problem with
// exact gradients (TuningProblem::ObjectiveGradient/ConstraintJacobian: the sensitivities of
// control/design_sensitivity.h) against finite differences (what the Ipopt adapter does without
// them: bounds-respecting central differences of Evaluate, 2 evaluations per variable), and of
// one evaluation, on the config's problem (default configs/tune_iibm_frlq_ipopt.yaml: three
// truth models, three free weights plus the epigraph variable, ~11,000 constraint rows). The
// point is the initial design; the gradient cache is defeated by a tiny change of x per call.
//
//   taskset -c 0 build-grad/benchmarks/tune_gradients_benchmark
//   FRLQ_TUNE_CONFIG=configs/tune_iibm_pd.yaml ... for another config.
// Run from the source directory (configs name their problem and parameter files relative to it).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "model/problem.h"
#include "tune/finite_difference.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"
#include "tuning_problem_fixture.h"

namespace {

using Fixture = frlq::benchmarks::TuningProblemFixture;

Fixture& Shared() {
  static Fixture* fixture =
      frlq::benchmarks::MakeTuningProblemFixture("configs/tune_iibm_frlq_ipopt.yaml").release();
  return *fixture;
}

Eigen::VectorXd Point(const frlq::TuningProblem& p, std::int64_t k) {
  Eigen::VectorXd x = p.initial_point();
  x[0] += 1e-9 * static_cast<double>(k % 1000);  // a new point each call: no cache hit
  return x;
}

void BM_Evaluate(benchmark::State& state) {
  frlq::TuningProblem& p = *Shared().problem;
  std::int64_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p.Evaluate(Point(p, ++k)).objective);
  state.SetLabel(std::to_string(Shared().models.size()) + " models, " +
                 std::to_string(p.num_constraints()) + " constraints");
}

void BM_GradientExact(benchmark::State& state) {
  frlq::TuningProblem& p = *Shared().problem;
  if (!p.HasGradients()) {
    state.SkipWithError(("no exact gradients: " + p.gradient_method()).c_str());
    return;
  }
  std::int64_t k = 0;
  for (auto _ : state) {
    const Eigen::VectorXd x = Point(p, ++k);
    benchmark::DoNotOptimize(p.ObjectiveGradient(x));
    benchmark::DoNotOptimize(p.ConstraintJacobian(x));
  }
}

void BM_GradientFiniteDifference(benchmark::State& state) {
  frlq::TuningProblem& p = *Shared().problem;
  const Eigen::VectorXd lower = p.lower_bounds(), upper = p.upper_bounds();
  const Eigen::Index m = p.num_constraints();
  const auto stacked = [&](const Eigen::VectorXd& at) {
    const frlq::ProblemEvaluation e = p.Evaluate(at);
    Eigen::VectorXd out(1 + m);
    out[0] = e.objective;
    out.tail(m) = e.constraints;
    return out;
  };
  std::int64_t k = 0;
  for (auto _ : state) {
    const Eigen::VectorXd x = Point(p, ++k);
    const Eigen::VectorXd value = stacked(x);  // Ipopt has it from eval_f/eval_g already
    state.PauseTiming();
    state.ResumeTiming();
    benchmark::DoNotOptimize(
        frlq::ComputeFiniteDifferenceJacobian(stacked, x, value, lower, upper).jacobian);
  }
}

BENCHMARK(BM_Evaluate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GradientExact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GradientFiniteDifference)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
