// Cost of the global verification (issue 10 item 5, `frlq tune --verify N`) on a tuning
// problem: one design-part evaluation (TuningProblem::EvaluateDesign, what each sample costs),
// the N-point Latin-hypercube verification and the default 31 x 31 landscape, on one thread.
// The problem is built once from the config (default configs/tune_iibm_frlq.yaml, three truth
// models); the points are around its initial design (the cost does not depend on the point).
//
//   taskset -c 0 build-verify/benchmarks/tune_verification_benchmark
//   FRLQ_TUNE_CONFIG=configs/tune_iibm_pd.yaml ... for another config.
// Run from the source directory (configs name their problem and parameter files relative to it).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "model/problem.h"
#include "tune/global_verification.h"
#include "tune/latin_hypercube.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"
#include "tuning_problem_fixture.h"

namespace {

using Fixture = frlq::benchmarks::TuningProblemFixture;

Fixture& Shared() {
  static Fixture* fixture =
      frlq::benchmarks::MakeTuningProblemFixture("configs/tune_iibm_frlq.yaml").release();
  return *fixture;
}

// The design part as the verification sees it ([0, 1] per free variable).
class DesignPart final : public frlq::OptimizationProblem {
 public:
  explicit DesignPart(frlq::TuningProblem& p) : p_(p), n_(p.design().num_free()) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return p_.num_design_constraints(); }
  Eigen::VectorXd lower_bounds() const override { return Eigen::VectorXd::Zero(n_); }
  Eigen::VectorXd upper_bounds() const override { return Eigen::VectorXd::Ones(n_); }
  Eigen::VectorXd initial_point() const override { return p_.design().initial_point(); }
  double Objective(const Eigen::VectorXd& x) override { return Evaluate(x).objective; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override { return Evaluate(x).constraints; }
  frlq::ProblemEvaluation Evaluate(const Eigen::VectorXd& x) override {
    return p_.EvaluateDesign(x);
  }

 private:
  frlq::TuningProblem& p_;
  int n_;
};

void BM_SampleEvaluation(benchmark::State& state) {
  Fixture& f = Shared();
  const int n = f.config.design.num_free();
  const Eigen::MatrixXd points = frlq::LatinHypercubeSample(n, 256, 1);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.problem->EvaluateDesign(points.col(k)).objective);
    k = (k + 1) % 256;
  }
  state.counters["models"] = static_cast<double>(f.models.size());
}

void BM_Verify(benchmark::State& state) {
  Fixture& f = Shared();
  DesignPart part(*f.problem);
  frlq::GlobalVerificationOptions options;
  options.samples = static_cast<int>(state.range(0));
  options.constraint_tolerance = f.config.optimizer.constraint_tolerance;
  frlq::GlobalVerificationSummary s;
  for (auto _ : state) s = frlq::VerifyGlobalOptimum(part, part.initial_point(), options);
  state.counters["feasible"] = s.feasible_samples;
  state.counters["samples"] = options.samples;
}

void BM_Landscape(benchmark::State& state) {
  Fixture& f = Shared();
  DesignPart part(*f.problem);
  const int points = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(frlq::ComputeLandscape(part, part.initial_point(), 0, 1, points,
                                                    f.config.optimizer.constraint_tolerance));
  }
  state.counters["evaluations"] = points * points;
}

}  // namespace

BENCHMARK(BM_SampleEvaluation)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Verify)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Landscape)->Arg(31)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
