// Speed of one design evaluation (the inner loop of tuning): FRLQ synthesis on the design model,
// a 1.5 s step on the 13-state IIBM model sampled at 1 kHz (sampled-data loop), step metrics,
// the disturbance amplitudes, with and without margins.
//
//   build-release/benchmarks/control_evaluation_benchmark --benchmark_min_time=1
// scripts/benchmark_evaluation_vs_scipy.sh runs it next to the numpy/scipy equivalent.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <string>

#include "control/design_evaluator.h"
#include "control/frlq_synthesis.h"
#include "model/problem.h"

namespace {

const frlq::Problem& IibmProblem() {
#ifdef FRLQ_SOURCE_DIR
  static const frlq::Problem problem =
      frlq::LoadProblem(std::string(FRLQ_SOURCE_DIR) + "/problems/iibm_axis1");
#else
  static const frlq::Problem problem = frlq::LoadProblem("problems/iibm_axis1");
#endif
  return problem;
}

frlq::DesignEvaluator MakeEvaluator(bool margins) {
  const frlq::Problem& problem = IibmProblem();
  frlq::EvaluationOptions options;
  options.servo_rate_hz = 1000.0;
  options.horizon_s = 1.5;
  options.compute_margins = margins;
  options.margins.num_points = 500;
  options.forward_disturbance_amplitude = 1.0;
  return frlq::DesignEvaluator(problem.truth.AssembleStateSpace(), problem.DefaultDesignModel(),
                               problem.spec, options);
}

void BM_EvaluateFrlqNoMargins(benchmark::State& state) {
  const frlq::DesignEvaluator evaluator = MakeEvaluator(false);
  double q = 1000.0;
  for (auto _ : state) {
    const frlq::DesignEvaluation e = evaluator.Evaluate(frlq::MakePaperWeights(0.02, 0.2, 1.0, q));
    benchmark::DoNotOptimize(e.step.peak_value);
    q = q == 1000.0 ? 1000.5 : 1000.0;  // defeat any caching
  }
}
BENCHMARK(BM_EvaluateFrlqNoMargins)->Unit(benchmark::kMicrosecond);

void BM_EvaluateFrlqWithMargins500(benchmark::State& state) {
  const frlq::DesignEvaluator evaluator = MakeEvaluator(true);
  for (auto _ : state) {
    const frlq::DesignEvaluation e = evaluator.Evaluate(frlq::MakePaperWeights());
    benchmark::DoNotOptimize(e.margins->phase_margin_deg);
  }
}
BENCHMARK(BM_EvaluateFrlqWithMargins500)->Unit(benchmark::kMicrosecond);

void BM_EvaluatePdNoMargins(benchmark::State& state) {
  const frlq::DesignEvaluator evaluator = MakeEvaluator(false);
  for (auto _ : state) {
    const frlq::DesignEvaluation e = evaluator.EvaluatePd(60.0, 2.0);
    benchmark::DoNotOptimize(e.step.peak_value);
  }
}
BENCHMARK(BM_EvaluatePdNoMargins)->Unit(benchmark::kMicrosecond);

void BM_SynthesisOnly(benchmark::State& state) {
  const frlq::StateSpace design = IibmProblem().DefaultDesignModel();
  for (auto _ : state) {
    const frlq::FrlqSynthesis s = frlq::SynthesizeFrlq(design, frlq::MakePaperWeights());
    benchmark::DoNotOptimize(s.K.data());
  }
}
BENCHMARK(BM_SynthesisOnly)->Unit(benchmark::kMicrosecond);

// Writes the continuous truth model (A, command column b, position/velocity rows) and the design
// model as JSON for scripts/benchmark_evaluation_vs_scipy.py, so both sides evaluate the same
// matrices.
void DumpModel(const std::string& path) {
  const frlq::Problem& problem = IibmProblem();
  const frlq::StateSpace truth = problem.truth.AssembleStateSpace();
  const frlq::StateSpace& design = problem.DefaultDesignModel();
  std::ofstream out(path);
  out << std::setprecision(17);
  auto matrix = [&](const Eigen::MatrixXd& M) {
    out << "[";
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      out << (i ? "," : "") << "[";
      for (Eigen::Index j = 0; j < M.cols(); ++j) out << (j ? "," : "") << M(i, j);
      out << "]";
    }
    out << "]";
  };
  out << "{\"A\":";
  matrix(truth.A);
  out << ",\"b\":";
  matrix(truth.B.col(truth.InputIndex("command")));
  out << ",\"cp\":";
  matrix(truth.C.row(truth.OutputIndex("carriage_position_m")));
  out << ",\"cv\":";
  matrix(truth.C.row(truth.OutputIndex("carriage_velocity_m_s")));
  out << ",\"design_A\":";
  matrix(design.A);
  out << ",\"design_B\":";
  matrix(design.B);
  out << "}\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (const char* path = std::getenv("FRLQ_DUMP_MODEL")) DumpModel(path);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
