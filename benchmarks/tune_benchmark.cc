// Wall time of whole tuning runs (issue 10, must-have 7): RunTuning on the canonical configs,
// once each (a run is seconds, not microseconds), on one thread. Prints per run: wall time,
// evaluations, termination, best objective, converged starts and the spread of the starts'
// optima, so backends and configs can be compared in one table.
//
//   taskset -c 0 build-speed/benchmarks/tune_benchmark --benchmark_filter=.
//   FRLQ_TUNE_CONFIGS="configs/a.yaml configs/b.yaml" ... to choose the configs.
// Run from the source directory (configs name their problem and parameter files relative to it).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "tune/tuning_config.h"
#include "tune/tuning_run.h"

namespace {

std::vector<std::string> Configs() {
  const char* env = std::getenv("FRLQ_TUNE_CONFIGS");
  std::istringstream in(env ? env
                            : "configs/tune_iibm_frlq.yaml configs/tune_iibm_frlq_ipopt.yaml "
                              "configs/tune_iibm_frlq_peak.yaml");
  std::vector<std::string> out;
  for (std::string path; in >> path;) out.push_back(path);
  return out;
}

void BM_TuneRun(benchmark::State& state, const std::string& path) {
  const frlq::TuningConfig config = frlq::LoadTuningConfig(path);
  frlq::TuningOutcome outcome;
  for (auto _ : state) outcome = frlq::RunTuning(config);
  const frlq::OptimizationSummary& s = outcome.summary;
  state.counters["evaluations"] = static_cast<double>(s.num_evaluations);
  state.counters["objective"] = outcome.worst_objective_metric;
  state.counters["converged_starts"] = s.num_converged_starts;
  state.counters["x_spread"] = s.start_spread;
  state.counters["f_spread"] = s.start_objective_spread;
  state.SetLabel(std::string(frlq::ToString(s.termination)) + " " + frlq::ToString(outcome.status));
  std::cerr << path << ": " << s.BriefReport() << "\n" << s.FullReport() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  for (const std::string& path : Configs()) {
    benchmark::RegisterBenchmark(("BM_TuneRun/" + path).c_str(),
                                 [path](benchmark::State& state) { BM_TuneRun(state, path); })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
