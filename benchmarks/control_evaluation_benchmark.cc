// Speed of one design evaluation (the inner loop of tuning): FRLQ synthesis on the design model,
// a 1.5 s step on the 13-state IIBM model at 1 kHz, step metrics, the disturbance amplitudes,
// with and without margins; on the raw (Table 1) and the calibrated truth model, with the
// sampled-data controller (PMAC) and the continuous one (the paper's SIMULINK model).
//
//   build-speed/benchmarks/control_evaluation_benchmark --benchmark_min_time=1
// scripts/benchmark_evaluation_vs_scipy.sh runs it next to the numpy/scipy equivalent and
// prints the ratios (CPU time, one core).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <string>

#include "control/design_evaluator.h"
#include "control/problem_settings.h"
#include "control/frlq_synthesis.h"
#include "model/problem.h"

namespace {

std::string SourcePath(const std::string& relative) {
#ifdef FRLQ_SOURCE_DIR
  return std::string(FRLQ_SOURCE_DIR) + "/" + relative;
#else
  return relative;
#endif
}

// Problem directory and calibrated parameters: the benchmark's problem, not the library's.
const char* kProblemDirectory = "problems/iibm_axis1";
const char* kCalibratedParameters = "results/identify_iibm/calibrated_parameters.yaml";

const frlq::Problem& RawProblem() {
  static const frlq::Problem problem = frlq::LoadProblem(SourcePath(kProblemDirectory));
  return problem;
}

const frlq::Problem& CalibratedProblem() {
  static const frlq::Problem problem =
      frlq::LoadProblem(SourcePath(kProblemDirectory), SourcePath(kCalibratedParameters));
  return problem;
}

enum Model { kRaw = 0, kCalibrated = 1 };

frlq::DesignEvaluator MakeEvaluator(Model model, frlq::ControllerImplementation implementation,
                                    bool margins) {
  const frlq::Problem& problem = model == kRaw ? RawProblem() : CalibratedProblem();
  frlq::EvaluationOptions options;
  options.implementation = implementation;
  options.servo_rate_hz = 1000.0;
  options.horizon_s = 1.5;
  options.disturbance_frequency_rad_s = 36.0;
  options.position_disturbance_amplitude_m = 10000.0 / problem.spec.counts_per_metre;
  options.compute_margins = margins;
  options.forward_disturbance_amplitude = 1.0;
  return frlq::DesignEvaluator(problem.truth.AssembleStateSpace(), problem.DefaultDesignModel(),
                               problem.spec, options);
}

// Args: {model, implementation (0 sampled-data, 1 continuous), margins (0/1)}.
void BM_EvaluateFrlq(benchmark::State& state) {
  const auto implementation = state.range(1) == 0 ? frlq::ControllerImplementation::kSampledData
                                                  : frlq::ControllerImplementation::kContinuous;
  const frlq::DesignEvaluator evaluator =
      MakeEvaluator(static_cast<Model>(state.range(0)), implementation, state.range(2) != 0);
  double q = 1000.0;
  for (auto _ : state) {
    const frlq::DesignEvaluation e = evaluator.Evaluate(frlq::MakeFirstOrderWeights(0.02, 0.2, 1.0, q));
    benchmark::DoNotOptimize(e.step.peak_value);
    q = q == 1000.0 ? 1000.5 : 1000.0;  // defeat any caching
  }
  state.SetLabel(std::string(state.range(0) == kRaw ? "raw" : "calibrated") + "/" +
                 frlq::ToString(implementation) + (state.range(2) ? "/margins" : "/no_margins"));
}
BENCHMARK(BM_EvaluateFrlq)
    ->ArgsProduct({{kRaw, kCalibrated}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_EvaluatePdNoMargins(benchmark::State& state) {
  const frlq::DesignEvaluator evaluator =
      MakeEvaluator(kRaw, frlq::ControllerImplementation::kSampledData, false);
  for (auto _ : state) {
    const frlq::DesignEvaluation e = evaluator.EvaluatePd(60.0, 2.0);
    benchmark::DoNotOptimize(e.step.peak_value);
  }
}
BENCHMARK(BM_EvaluatePdNoMargins)->Unit(benchmark::kMicrosecond);

void BM_SynthesisOnly(benchmark::State& state) {
  const frlq::StateSpace design = RawProblem().DefaultDesignModel();
  for (auto _ : state) {
    const frlq::FrlqSynthesis s = frlq::SynthesizeFrlq(design, frlq::MakeFirstOrderWeights(0.02, 0.2, 1.0, 1000.0));
    benchmark::DoNotOptimize(s.K.data());
  }
}
BENCHMARK(BM_SynthesisOnly)->Unit(benchmark::kMicrosecond);

// Writes the continuous truth models (A, command column b, position/velocity rows), the design
// model and the spec numbers as JSON for scripts/benchmark_evaluation_vs_scipy.py, so both sides
// evaluate the same matrices.
void DumpModels(const std::string& path) {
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
  const frlq::Problem& raw = RawProblem();
  const frlq::StateSpace& design = raw.DefaultDesignModel();
  const frlq::FeedbackSignals signals = frlq::FeedbackSignalsOf(raw.spec);
  out << "{\"design_A\":";
  matrix(design.A);
  out << ",\"design_B\":";
  matrix(design.B);
  out << ",\"travel_m\":" << raw.spec.travel_m << ",\"band_m\":" << raw.spec.settling_band_m
      << ",\"counts_per_metre\":" << raw.spec.counts_per_metre;
  const char* names[] = {"raw", "calibrated"};
  for (int model = 0; model < 2; ++model) {
    const frlq::StateSpace truth =
        (model == 0 ? RawProblem() : CalibratedProblem()).truth.AssembleStateSpace();
    out << ",\"" << names[model] << "\":{\"A\":";
    matrix(truth.A);
    out << ",\"b\":";
    matrix(truth.B.col(truth.InputIndex(signals.command_input)));
    out << ",\"cp\":";
    matrix(truth.C.row(truth.OutputIndex(signals.position_output)));
    out << ",\"cv\":";
    matrix(truth.C.row(truth.OutputIndex(signals.velocity_output)));
    out << "}";
  }
  out << "}\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (const char* path = std::getenv("FRLQ_DUMP_MODEL")) DumpModels(path);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
