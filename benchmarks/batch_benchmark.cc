// Per-job CPU of the batch engine's sequential parts (issue 15, item 9; docs/batch_scaling.md):
// planning a sweep, the resume scan of a finished batch folder, the final outputs, and the
// coordinator's handling of one worker record (the compact EncodeJobOutcome form against the
// record's JSON, which it replaced). The end-to-end figures (processes, MPI) come from
// scripts/benchmark_batch_load.sh; these isolate the engine's own code from process start-up.
//
//   build/benchmarks/batch_benchmark [--benchmark_filter=Scan]
//
// Each benchmark builds its batch (base config, batch file, and for the scan a folder of N
// finished jobs written with the engine's own WriteJobRecord) in a fresh temporary folder.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "batch/batch_engine.h"
#include "batch/batch_outputs.h"
#include "batch/batch_plan.h"
#include "batch/batch_spec.h"
#include "batch/job_record.h"
#include "core/result_directory.h"

namespace {
namespace fs = std::filesystem;
using frlq::batch::BatchPlan;

// A base config of the shape of tests/data/batch/base_config.yaml (a run config's top-level
// output_directory, nested maps, a sequence, the fake job's block).
constexpr const char* kBaseConfig = R"(output_directory: results/should_be_replaced
optimizer:
  backend: nlopt
  seed: 1
models:
  carriage_offsets_m: [0.0]
stages:
  - {gain: 1.0}
  - {gain: 2.0}
fake:
  value: 1.0
  exit_code: 0
)";

// A fresh folder holding base.yaml and a batch file sweeping fake.value over 1..jobs.
struct Workspace {
  explicit Workspace(int jobs, const std::string& name) {
    root = fs::temp_directory_path() /
           ("frlq_batch_benchmark_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    std::ofstream(root / "base.yaml") << kBaseConfig;
    std::string values;
    for (int i = 1; i <= jobs; ++i) values += (i > 1 ? ", " : "") + std::to_string(i);
    batch_file = (root / "batch.yaml").string();
    std::ofstream(batch_file) << "batch_name: load\nkind: evaluate\nbase_config: "
                              << (root / "base.yaml").string()
                              << "\noutput_directory: " << (root / "out").string()
                              << "\nsweep:\n  fake.value: [" << values
                              << "]\nsummary_columns:\n  value: /value\n";
  }
  ~Workspace() {
    std::error_code ignored;
    fs::remove_all(root, ignored);
  }
  fs::path root;
  std::string batch_file;
};

// Writes what a finished run leaves per job: result/result.json and job.json.
void FinishEveryJob(const BatchPlan& plan) {
  for (const auto& job : plan.jobs) {
    fs::create_directories(plan.ResultDirectoryOf(job));
    std::ofstream(plan.ResultJsonPath(job))
        << R"({"kind": "evaluate", "value": )" << job.index + 1 << "}\n";
    frlq::batch::JobOutcome outcome;
    outcome.launched = true;
    outcome.exit_code = 0;
    frlq::batch::JobRecord record = frlq::batch::MakeJobRecord(plan, job, outcome, true);
    record.summary_values = {std::to_string(job.index + 1)};
    frlq::batch::WriteJobRecord(plan.RecordPath(job), record);
  }
}

void BM_PlanBatch(benchmark::State& state) {
  const Workspace workspace(static_cast<int>(state.range(0)), "plan");
  for (auto _ : state) {
    BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
    benchmark::DoNotOptimize(plan.jobs.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["us_per_job"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * 1e-6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlanBatch)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_ScanFinishedJobs(benchmark::State& state) {
  const Workspace workspace(static_cast<int>(state.range(0)), "scan");
  const BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
  FinishEveryJob(plan);
  for (auto _ : state) {
    const auto resume = frlq::batch::ScanFinishedJobs(plan, frlq::batch::FailedJobPolicy::kRetry);
    if (!resume.pending.empty()) state.SkipWithError("a finished job was not recognised");
    benchmark::DoNotOptimize(resume.reused.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["us_per_job"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * 1e-6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ScanFinishedJobs)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_WriteBatchOutputs(benchmark::State& state) {
  const Workspace workspace(static_cast<int>(state.range(0)), "outputs");
  const BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
  FinishEveryJob(plan);
  const auto resume = frlq::batch::ScanFinishedJobs(plan, frlq::batch::FailedJobPolicy::kRetry);
  frlq::batch::BatchSummary summary;
  for (const auto& record : resume.reused) summary.records.push_back(*record);
  frlq::batch::CountRecords(summary);
  for (auto _ : state) frlq::batch::WriteBatchOutputs(plan, summary, "frlq batch benchmark");
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["us_per_job"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * 1e-6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WriteBatchOutputs)->Arg(10000)->Unit(benchmark::kMillisecond);

// The three outputs' texts alone (no files): which of them the outputs' time goes to.
enum class OutputText { kSummaryCsv, kBatchJson, kReportHtml };
void BM_OutputText(benchmark::State& state, OutputText which) {
  const Workspace workspace(static_cast<int>(state.range(0)), "texts");
  const BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
  FinishEveryJob(plan);
  const auto resume = frlq::batch::ScanFinishedJobs(plan, frlq::batch::FailedJobPolicy::kRetry);
  frlq::batch::BatchSummary summary;
  for (const auto& record : resume.reused) summary.records.push_back(*record);
  frlq::batch::CountRecords(summary);
  for (auto _ : state) {
    switch (which) {
      case OutputText::kSummaryCsv:
        benchmark::DoNotOptimize(frlq::batch::SummaryCsvText(plan, summary));
        break;
      case OutputText::kBatchJson:
        benchmark::DoNotOptimize(frlq::batch::BatchJsonText(plan, summary, "frlq batch b"));
        break;
      case OutputText::kReportHtml:
        benchmark::DoNotOptimize(frlq::batch::BatchReportHtml(plan, summary, "frlq batch b"));
        break;
    }
  }
  state.counters["us_per_job"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * 1e-6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_OutputText, summary_csv, OutputText::kSummaryCsv)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OutputText, batch_json, OutputText::kBatchJson)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OutputText, report_html, OutputText::kReportHtml)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);

// What `frlq batch` does on a resume with every job finished, in-process: load the batch file,
// plan, scan, make the (no) pending configs, write the outputs (the process start-up, the lock
// and the stale-file cleaning are left out; scripts/benchmark_batch_load.sh times the command).
void BM_ResumeFinishedBatch(benchmark::State& state) {
  const Workspace workspace(static_cast<int>(state.range(0)), "resume");
  {
    const BatchPlan plan =
        frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
    FinishEveryJob(plan);
  }
  for (auto _ : state) {
    BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
    const auto resume = frlq::batch::ScanFinishedJobs(plan, frlq::batch::FailedJobPolicy::kRetry);
    if (!resume.pending.empty()) state.SkipWithError("a finished job was not recognised");
    frlq::batch::GenerateConfigs(plan, resume.pending);
    frlq::batch::BatchSummary summary;
    for (const auto& record : resume.reused) summary.records.push_back(*record);
    frlq::batch::CountRecords(summary);
    frlq::batch::WriteBatchOutputs(plan, summary, "frlq batch benchmark");
  }
  state.counters["us_per_job"] = benchmark::Counter(
      static_cast<double>(state.range(0)) * 1e-6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ResumeFinishedBatch)->Arg(10000)->Unit(benchmark::kMillisecond);

// What the coordinator does with one worker record: decode it (and complete it from the plan).
frlq::batch::JobRecord ExampleRecord(const BatchPlan& plan) {
  frlq::batch::JobOutcome outcome;
  outcome.launched = true;
  outcome.exit_code = 0;
  outcome.wall_time_s = 0.0123;
  outcome.stderr_tail = "a line of the job's standard error\n";
  frlq::batch::JobRecord record = frlq::batch::MakeJobRecord(plan, plan.jobs[7], outcome, true);
  record.summary_values = {"8"};
  return record;
}

void BM_DecodeJobOutcome(benchmark::State& state) {
  const Workspace workspace(10, "decode");
  const BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
  const std::string message = frlq::batch::EncodeJobOutcome(ExampleRecord(plan));
  for (auto _ : state) {
    benchmark::DoNotOptimize(frlq::batch::DecodeJobOutcome(message, plan));
  }
  state.counters["bytes"] = static_cast<double>(message.size());
}
BENCHMARK(BM_DecodeJobOutcome);

// The previous transport: the record's JSON text, parsed by the coordinator.
void BM_ParseJobRecordJson(benchmark::State& state) {
  const Workspace workspace(10, "json");
  const BatchPlan plan = frlq::batch::PlanBatch(frlq::batch::LoadBatchSpec(workspace.batch_file));
  const std::string text = ExampleRecord(plan).ToJson().dump();
  for (auto _ : state) {
    benchmark::DoNotOptimize(frlq::batch::JobRecord::FromJson(nlohmann::json::parse(text)));
  }
  state.counters["bytes"] = static_cast<double>(text.size());
}
BENCHMARK(BM_ParseJobRecordJson);

}  // namespace

BENCHMARK_MAIN();
