// The engine with an in-process fake runner (resume, retry, failure isolation, records, summary
// extraction) and with real subprocesses of /bin/sh (a failing and a crashing job are recorded,
// the others complete).
#include "batch/batch_engine.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>

#include "batch/batch_outputs.h"
#include "core/result_directory.h"

namespace frlq::batch {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const std::string kBase = std::string(FRLQ_SOURCE_DIR) + "/tests/data/batch/base_config.yaml";

fs::path FreshDirectory(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("frlq_batch_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

BatchPlan Plan(const fs::path& output, const std::string& body) {
  const std::string text = "batch_name: t\nkind: evaluate\nbase_config: " + kBase +
                           "\noutput_directory: " + output.string() + "\n" +
                           "summary_columns: {value: /value, second: /nested/list/1, "
                           "missing: /no/such/key, spec_met: /spec_met}\n" +
                           body;
  return PlanBatch(ParseBatchSpec(text, "engine.yaml"));
}

// Runs a job in-process the way fake_frlq_job does: reads the generated config's `fake` block.
class FakeRunner : public JobRunner {
 public:
  JobOutcome Run(const JobRequest& request) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++calls_[request.id];
    }
    if (throw_for_ == request.id) throw std::runtime_error("runner exploded");
    const YAML::Node config = YAML::LoadFile(request.config_path.string());
    const YAML::Node fake = config["fake"];
    JobOutcome outcome;
    outcome.launched = true;
    outcome.wall_time_s = 0.01;
    if (fake["crash"].as<bool>(false)) {
      outcome.signal = SIGSEGV;
      return outcome;
    }
    outcome.exit_code = fake["exit_code"].as<int>(0);
    if (outcome.exit_code >= 2) {
      outcome.stderr_tail = "frlq: error: bad input\n";
      return outcome;
    }
    const double value = fake["value"].as<double>(0.0);
    ResultDirectory result(config["output_directory"].as<std::string>());
    result.Write("result.json", json{{"value", value},
                                     {"nested", {{"list", {value, 2 * value}}}},
                                     {"spec_met", outcome.exit_code == 0}}
                                    .dump());
    result.Commit();
    return outcome;
  }
  int Calls(const std::string& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto found = calls_.find(id);
    return found == calls_.end() ? 0 : found->second;
  }
  int TotalCalls() const {
    std::lock_guard<std::mutex> lock(mutex_);
    int total = 0;
    for (const auto& [id, n] : calls_) total += n;
    return total;
  }
  std::string throw_for_;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, int> calls_;
};

BatchSummary RunAll(const BatchPlan& plan, JobRunner& runner,
                    FailedJobPolicy policy = FailedJobPolicy::kRetry, int parallel = 2) {
  LocalRunOptions options;
  options.parallel_jobs = parallel;
  return RunBatchLocally(plan, ScanFinishedJobs(plan, policy), options, runner, nullptr);
}

// Four jobs: ok, spec not met (exit 1), bad input (exit 2), crash (signal).
const char* const kMixedJobs = R"(jobs:
  - {name: good, overrides: {fake.value: 2.5}}
  - {name: unmet, overrides: {fake.value: 1.5, fake.exit_code: 1}}
  - {name: bad, overrides: {fake.exit_code: 2}}
  - {name: crash, overrides: {fake.crash: true}}
)";

TEST(BatchEngine, FailingJobsAreRecordedAndOthersComplete) {
  const fs::path out = FreshDirectory("mixed");
  const BatchPlan plan = Plan(out, kMixedJobs);
  FakeRunner runner;
  const BatchSummary summary = RunAll(plan, runner);
  ASSERT_EQ(summary.records.size(), 4u);
  EXPECT_EQ(summary.records[0].status, JobStatus::kOk);
  EXPECT_EQ(summary.records[1].status, JobStatus::kSpecNotMet);
  EXPECT_EQ(summary.records[2].status, JobStatus::kFailed);
  EXPECT_EQ(summary.records[2].exit_code, 2);
  EXPECT_NE(summary.records[2].message.find("bad input"), std::string::npos);
  EXPECT_EQ(summary.records[3].status, JobStatus::kFailed);
  EXPECT_EQ(summary.records[3].signal, SIGSEGV);
  EXPECT_EQ(summary.ok, 1);
  EXPECT_EQ(summary.spec_not_met, 1);
  EXPECT_EQ(summary.failed, 2);
  EXPECT_EQ(summary.ran, 4);
  EXPECT_FALSE(summary.AllOk());
  EXPECT_NE(summary.FullReport().find("0003-crash: failed"), std::string::npos)
      << summary.FullReport();
  // Every job has its config and an atomically written job.json that reads back.
  for (const PlannedJob& job : plan.jobs) {
    EXPECT_EQ(ReadWholeFile(plan.ConfigPath(job)), ConfigTextOf(plan, job));
    const auto record = ReadJobRecord(plan.RecordPath(job));
    ASSERT_TRUE(record) << job.id;
    EXPECT_EQ(record->id, job.id);
    EXPECT_EQ(record->config_hash, StableHash(ConfigTextOf(plan, job)));
    EXPECT_EQ(record->config_key, job.config_key);
    EXPECT_EQ(record->status, summary.records[static_cast<std::size_t>(job.index)].status);
    for (const auto& entry : fs::directory_iterator(plan.JobDirectory(job))) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
          << "temporary file left: " << entry.path();
    }
  }
  fs::remove_all(out);
}

TEST(BatchEngine, SummaryValuesComeFromJsonPointers) {
  const fs::path out = FreshDirectory("pointers");
  const BatchPlan plan = Plan(out, kMixedJobs);
  FakeRunner runner;
  const BatchSummary summary = RunAll(plan, runner);
  // Columns: value, second, missing, spec_met.
  const std::vector<std::string> good = {"2.5", "5.0", "", "true"};
  EXPECT_EQ(summary.records[0].summary_values, good);
  const std::vector<std::string> unmet = {"1.5", "3.0", "", "false"};
  EXPECT_EQ(summary.records[1].summary_values, unmet);
  const std::vector<std::string> none = {"", "", "", ""};
  EXPECT_EQ(summary.records[2].summary_values, none);  // no result.json
  fs::remove_all(out);
}

TEST(BatchEngine, RerunSkipsFinishedJobsAndRetriesFailedOnes) {
  const fs::path out = FreshDirectory("resume");
  const BatchPlan plan = Plan(out, kMixedJobs);
  FakeRunner first;
  RunAll(plan, first);
  EXPECT_EQ(first.TotalCalls(), 4);

  const ResumeState state = ScanFinishedJobs(plan, FailedJobPolicy::kRetry);
  EXPECT_EQ(state.pending, (std::vector<int>{2, 3}));  // the two failed jobs
  ASSERT_TRUE(state.reused[0]);
  EXPECT_TRUE(state.reused[0]->reused);

  FakeRunner second;
  const BatchSummary summary = RunAll(plan, second);
  EXPECT_EQ(second.Calls(plan.jobs[0].id), 0);
  EXPECT_EQ(second.Calls(plan.jobs[1].id), 0);
  EXPECT_EQ(second.Calls(plan.jobs[2].id), 1);
  EXPECT_EQ(second.Calls(plan.jobs[3].id), 1);
  EXPECT_EQ(summary.reused, 2);
  EXPECT_EQ(summary.ran, 2);
  EXPECT_EQ(summary.records[0].status, JobStatus::kOk);  // kept from the first run
  EXPECT_EQ(summary.records[0].summary_values[0], "2.5");
  fs::remove_all(out);
}

TEST(BatchEngine, NoRetryKeepsFailedRecords) {
  const fs::path out = FreshDirectory("keep");
  const BatchPlan plan = Plan(out, kMixedJobs);
  FakeRunner first;
  RunAll(plan, first);
  FakeRunner second;
  const BatchSummary summary = RunAll(plan, second, FailedJobPolicy::kKeep);
  EXPECT_EQ(second.TotalCalls(), 0);
  EXPECT_EQ(summary.reused, 4);
  EXPECT_EQ(summary.failed, 2);
  fs::remove_all(out);
}

TEST(BatchEngine, MissingResultDirectoryOrChangedConfigRunsAgain) {
  const fs::path out = FreshDirectory("invalidate");
  const BatchPlan plan = Plan(out, "sweep: {fake.value: [1, 2, 3]}\n");
  FakeRunner first;
  RunAll(plan, first);
  fs::remove_all(plan.ResultDirectoryOf(plan.jobs[0]));      // result gone
  std::ofstream(plan.RecordPath(plan.jobs[1])) << "{ torn";  // unreadable record
  const ResumeState state = ScanFinishedJobs(plan, FailedJobPolicy::kRetry);
  EXPECT_EQ(state.pending, (std::vector<int>{0, 1}));

  // A new single-valued axis keeps the ids but changes every config: every job runs again.
  const BatchPlan other = Plan(out, "sweep: {fake.value: [1, 2, 3], fake.sleep_s: [0]}\n");
  ASSERT_EQ(other.jobs[2].id, plan.jobs[2].id);
  EXPECT_NE(other.jobs[2].config_key, plan.jobs[2].config_key);
  EXPECT_NE(ConfigTextOf(other, other.jobs[2]), ConfigTextOf(plan, plan.jobs[2]));
  EXPECT_EQ(ScanFinishedJobs(other, FailedJobPolicy::kRetry).pending.size(), 3u);
  fs::remove_all(out);
}

// Resume by config key (job.json config_key): with the base config and overrides unchanged no
// job runs again and no config text is made for the scan; a changed base config value reruns
// every job, a changed override value only its job; a base config edited in a comment only (key
// changed, text not) and records of the version before the key (no config_key: compared by
// config_hash) rerun none. After each resume the records equal a clean run's.
TEST(BatchEngine, ConfigKeyDecidesWhichJobsRunAgain) {
  const fs::path out = FreshDirectory("config_key");
  const fs::path base = out.string() + "_base.yaml";
  const std::string base_text = ReadWholeFile(kBase);
  const std::string sweep = "sweep: {fake.value: [1, 2, 3, 4]}\n";
  auto plan_of = [&](const std::string& text, const std::string& body) {
    std::ofstream(base) << text;
    const std::string batch = "batch_name: t\nkind: evaluate\nbase_config: " + base.string() +
                              "\noutput_directory: " + out.string() +
                              "\nsummary_columns: {value: /value, twice: /nested/list/1}\n" + body;
    return PlanBatch(ParseBatchSpec(batch, "key.yaml"));
  };
  auto values = [](const BatchSummary& summary) {
    std::vector<std::vector<std::string>> rows;
    for (const JobRecord& r : summary.records) rows.push_back(r.summary_values);
    return rows;
  };
  const BatchPlan plan = plan_of(base_text, sweep);
  FakeRunner first;
  const BatchSummary clean = RunAll(plan, first);
  ASSERT_EQ(first.TotalCalls(), 4);

  // Unchanged: every job finished by key; the scan makes no config text.
  const BatchPlan again = plan_of(base_text, sweep);
  const ResumeState state = ScanFinishedJobs(again, FailedJobPolicy::kRetry);
  EXPECT_TRUE(state.pending.empty());
  for (const PlannedJob& job : again.jobs) EXPECT_TRUE(job.config_text.empty()) << job.id;
  FakeRunner unchanged;
  EXPECT_EQ(values(RunAll(again, unchanged)), values(clean));
  EXPECT_EQ(unchanged.TotalCalls(), 0);

  // A comment in the base config: other key, same config text: reused.
  FakeRunner commented;
  RunAll(plan_of(base_text + "# only a comment\n", sweep), commented);
  EXPECT_EQ(commented.TotalCalls(), 0);

  // Records of the previous version (no config_key): compared by config hash, reused.
  for (const PlannedJob& job : plan.jobs) {
    json old = json::parse(ReadWholeFile(plan.RecordPath(job)));
    ASSERT_EQ(old.at("config_key"), job.config_key);
    old.erase("config_key");
    WriteFileAtomically(plan.RecordPath(job), old.dump(2));
  }
  FakeRunner old_records;
  EXPECT_EQ(values(RunAll(plan_of(base_text, sweep), old_records)), values(clean));
  EXPECT_EQ(old_records.TotalCalls(), 0);

  // One override value changed: only that job runs.
  FakeRunner one_override;
  const BatchSummary changed = RunAll(plan_of(base_text, "sweep: {fake.value: [1, 2, 7, 4]}\n"),
                                      one_override);
  EXPECT_EQ(one_override.TotalCalls(), 1);
  EXPECT_EQ(changed.ran, 1);
  EXPECT_EQ(changed.records[2].summary_values[0], "7.0");

  // The base config's value of a key no override sets: every job runs again, and the records
  // written now carry the new key, so the next resume reruns none.
  std::string edited = base_text;
  const auto at = edited.find("seed: 1");
  ASSERT_NE(at, std::string::npos);
  edited.replace(at, 7, "seed: 5");
  const BatchPlan edited_plan = plan_of(edited, sweep);
  FakeRunner rerun;
  const BatchSummary after = RunAll(edited_plan, rerun);
  EXPECT_EQ(rerun.TotalCalls(), 4);
  EXPECT_EQ(values(after), values(clean));
  for (const PlannedJob& job : edited_plan.jobs) {
    EXPECT_EQ(ReadJobRecord(edited_plan.RecordPath(job))->config_key, job.config_key);
    EXPECT_NE(ReadWholeFile(edited_plan.ConfigPath(job)).find("seed: 5"), std::string::npos);
  }
  FakeRunner settled;
  RunAll(plan_of(edited, sweep), settled);
  EXPECT_EQ(settled.TotalCalls(), 0);
  fs::remove_all(out);
  fs::remove(base);
}

TEST(BatchEngine, RunnerExceptionFailsOnlyThatJob) {
  const fs::path out = FreshDirectory("throw");
  const BatchPlan plan = Plan(out, "sweep: {fake.value: [1, 2, 3]}\n");
  FakeRunner runner;
  runner.throw_for_ = plan.jobs[1].id;
  const BatchSummary summary = RunAll(plan, runner, FailedJobPolicy::kRetry, 1);
  EXPECT_EQ(summary.records[0].status, JobStatus::kOk);
  EXPECT_EQ(summary.records[1].status, JobStatus::kFailed);
  EXPECT_NE(summary.records[1].message.find("runner exploded"), std::string::npos);
  EXPECT_EQ(summary.records[2].status, JobStatus::kOk);
  fs::remove_all(out);
}

TEST(BatchEngine, ExitZeroWithoutResultIsAFailure) {
  const fs::path out = FreshDirectory("noresult");
  const BatchPlan plan = Plan(out, "");
  JobOutcome outcome;
  outcome.launched = true;
  outcome.exit_code = 0;
  const JobRecord record = MakeJobRecord(plan, plan.jobs[0], outcome, false);
  EXPECT_EQ(record.status, JobStatus::kFailed);
  EXPECT_NE(record.message.find("no result directory"), std::string::npos);
}

TEST(BatchEngine, InvalidOptionsAreContractErrors) {
  LocalRunOptions options;
  options.parallel_jobs = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("parallel_jobs"), std::string::npos);
}

TEST(JobRecord, JsonRoundTrip) {
  JobRecord r;
  r.id = "0001-x";
  r.index = 1;
  r.kind = "tune";
  r.base_config = "b.yaml";
  r.overrides = json{{"optimizer.seed", 2}};
  r.config_hash = "abc";
  r.status = JobStatus::kSpecNotMet;
  r.exit_code = 1;
  r.message = "m";
  r.wall_time_s = 1.25;
  r.finished_utc = "2026-01-01T00:00:00Z";
  r.host = "h";
  r.summary_values = {"1", ""};
  const JobRecord back = JobRecord::FromJson(r.ToJson());
  EXPECT_EQ(back.ToJson(), r.ToJson());
  EXPECT_THROW(JobRecord::FromJson(json{{"id", "x"}}), std::runtime_error);
}

// A resume takes the summary values from job.json when they came from the batch's columns: the
// result file is not read (here: removed, its folder kept). With other columns, or a record of
// an older version without summary_source, the values are read from the result file again.
TEST(BatchEngine, ResumeTakesSummaryValuesFromJobJsonWhenTheColumnsMatch) {
  const fs::path out = FreshDirectory("summary_source");
  const BatchPlan plan = Plan(out, "sweep: {fake.value: [1, 2, 3]}\n");
  FakeRunner first;
  RunAll(plan, first);
  const json record = json::parse(ReadWholeFile(plan.RecordPath(plan.jobs[0])));
  EXPECT_EQ(record.at("summary_source").at("file"), "result.json");
  EXPECT_EQ(record.at("summary_source").at("pointers").size(), 4u);

  fs::remove(plan.ResultJsonPath(plan.jobs[0]));  // read again would give ""
  ResumeState state = ScanFinishedJobs(plan, FailedJobPolicy::kRetry);
  ASSERT_TRUE(state.pending.empty());
  EXPECT_EQ(state.reused[0]->summary_values[0], "1.0");  // from job.json

  // Other columns (same jobs, same configs): read from the result files.
  const std::string text = "batch_name: t\nkind: evaluate\nbase_config: " + kBase +
                           "\noutput_directory: " + out.string() +
                           "\nsummary_columns: {twice: /nested/list/1}\n" +
                           "sweep: {fake.value: [1, 2, 3]}\n";
  const BatchPlan other = PlanBatch(ParseBatchSpec(text, "other.yaml"));
  state = ScanFinishedJobs(other, FailedJobPolicy::kRetry);
  ASSERT_TRUE(state.pending.empty());
  EXPECT_EQ(state.reused[0]->summary_values, std::vector<std::string>{""});  // file removed
  EXPECT_EQ(state.reused[1]->summary_values, std::vector<std::string>{"4.0"});

  // A job.json of the previous version (no summary_source) with stale values: read again.
  json old = json::parse(ReadWholeFile(plan.RecordPath(plan.jobs[2])));
  old.erase("summary_source");
  old["summary_values"] = {"stale", "stale", "stale", "stale"};
  WriteFileAtomically(plan.RecordPath(plan.jobs[2]), old.dump(2));
  state = ScanFinishedJobs(plan, FailedJobPolicy::kRetry);
  ASSERT_TRUE(state.pending.empty());  // still finished: same id and config hash
  EXPECT_EQ(state.reused[2]->summary_values[0], "3.0");
  EXPECT_EQ(state.reused[2]->summary_values[1], "6.0");
  fs::remove_all(out);
}

// The compact record an MPI worker sends: 200 random records decode to the record the worker
// had (the planned fields from the coordinator's plan); a truncated, corrupted or foreign
// message and an index outside the plan are errors, never a wrong record.
TEST(JobRecord, OutcomeTransportRoundTripsRandomRecords) {
  const fs::path out = FreshDirectory("transport");
  const BatchPlan plan = Plan(out, "sweep: {fake.value: [1, 2, 3, 4, 5, 6, 7, 8]}\n");
  std::mt19937 rng(15);
  auto random_text = [&](std::size_t longest) {
    std::string text(std::uniform_int_distribution<std::size_t>(0, longest)(rng), '\0');
    for (char& c : text) c = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    return text;
  };
  for (int draw = 0; draw < 200; ++draw) {
    JobOutcome outcome;
    outcome.launched = true;
    outcome.exit_code = std::uniform_int_distribution<int>(-1, 3)(rng);
    outcome.signal = draw % 7 == 0 ? 9 : 0;
    outcome.wall_time_s = std::uniform_real_distribution<double>(0, 1e4)(rng);
    outcome.stderr_tail = random_text(5000);
    const auto& job = plan.jobs[static_cast<std::size_t>(draw) % plan.jobs.size()];
    JobRecord record = MakeJobRecord(plan, job, outcome, draw % 3 != 0);
    record.host = random_text(40);
    for (std::size_t c = 0; c < plan.spec.summary_columns.size(); ++c) {
      record.summary_values.push_back(random_text(30));
    }
    const std::string message = EncodeJobOutcome(record);
    const JobRecord back = DecodeJobOutcome(message, plan);
    ASSERT_EQ(back.ToJson(), record.ToJson()) << "draw " << draw;
    // Every proper prefix is refused.
    const std::size_t cut = std::uniform_int_distribution<std::size_t>(0, message.size() - 1)(rng);
    EXPECT_THROW(DecodeJobOutcome(std::string_view(message).substr(0, cut), plan),
                 std::runtime_error);
  }
  JobRecord record = MakeJobRecord(plan, plan.jobs[0], JobOutcome{}, false);
  std::string message = EncodeJobOutcome(record);
  EXPECT_THROW(DecodeJobOutcome(message + "x", plan), std::runtime_error);  // trailing bytes
  std::string foreign = message;
  foreign[0] = '{';
  EXPECT_THROW(DecodeJobOutcome(foreign, plan), std::runtime_error);
  record.index = 99;
  EXPECT_THROW(DecodeJobOutcome(EncodeJobOutcome(record), plan), std::runtime_error);
  record.index = -1;
  EXPECT_THROW(DecodeJobOutcome(EncodeJobOutcome(record), plan), std::runtime_error);
}

TEST(JobRecord, YamlToJsonTypes) {
  EXPECT_EQ(YamlToJson(YAML::Load("3")), json(3));
  EXPECT_EQ(YamlToJson(YAML::Load("-0.25")), json(-0.25));
  EXPECT_EQ(YamlToJson(YAML::Load("true")), json(true));
  EXPECT_EQ(YamlToJson(YAML::Load("'3'")), json("3"));  // quoted stays a string
  EXPECT_EQ(YamlToJson(YAML::Load("nlopt")), json("nlopt"));
  EXPECT_EQ(YamlToJson(YAML::Load("[1, {a: b}]")), json::parse(R"([1, {"a": "b"}])"));
}

// Real subprocesses: /bin/sh plays frlq. $1 is the kind, $2 the config path; the config's fake
// block decides: exit 3 (internal error), a SIGKILL of itself, or a result.
const char* const kShellJob = R"(
config="$2"
result="$(dirname "$config")/result"
if grep -q 'exit_code: 3' "$config"; then echo "internal error: boom" >&2; exit 3; fi
if grep -q 'crash: true' "$config"; then kill -KILL $$; fi
mkdir -p "$result" && echo '{"value": 7, "kind": "'"$1"'"}' > "$result/result.json"
)";

TEST(SubprocessJobRunner, CrashingAndFailingJobsAreRecordedAndOthersContinue) {
  const fs::path out = FreshDirectory("subprocess");
  const BatchPlan plan = Plan(out, R"(jobs:
  - {name: first, overrides: {fake.value: 1}}
  - {name: internal, overrides: {fake.exit_code: 3}}
  - {name: killed, overrides: {fake.crash: true}}
  - {name: last, overrides: {fake.value: 2}}
)");
  SubprocessJobRunnerOptions options;
  options.executable = "/bin/sh";
  options.leading_arguments = {"-c", kShellJob, "sh"};
  SubprocessJobRunner runner(options);
  const BatchSummary summary = RunAll(plan, runner);
  ASSERT_EQ(summary.records.size(), 4u);
  EXPECT_EQ(summary.records[0].status, JobStatus::kOk) << summary.records[0].message;
  EXPECT_EQ(summary.records[0].summary_values[0], "7");
  EXPECT_EQ(summary.records[1].status, JobStatus::kFailed);
  EXPECT_EQ(summary.records[1].exit_code, 3);
  EXPECT_NE(summary.records[1].message.find("internal error: boom"), std::string::npos);
  EXPECT_EQ(summary.records[2].status, JobStatus::kFailed);
  EXPECT_EQ(summary.records[2].signal, SIGKILL);
  EXPECT_EQ(summary.records[3].status, JobStatus::kOk);
  EXPECT_TRUE(fs::exists(plan.JobDirectory(plan.jobs[1]) / "stderr.txt"));
  fs::remove_all(out);
}

TEST(SubprocessJobRunner, MissingProgramIsAFailedJob) {
  const fs::path out = FreshDirectory("noprogram");
  const BatchPlan plan = Plan(out, "");
  SubprocessJobRunnerOptions options;
  options.executable = "/nonexistent/frlq";
  SubprocessJobRunner runner(options);
  const BatchSummary summary = RunAll(plan, runner);
  EXPECT_EQ(summary.records[0].status, JobStatus::kFailed);
  EXPECT_NE(summary.records[0].message.find("cannot start"), std::string::npos);
  fs::remove_all(out);
}

TEST(SubprocessJobRunner, MpiLauncherVariablesAreNotPassedToJobs) {
  const fs::path out = FreshDirectory("environment");
  const BatchPlan plan = Plan(out, "");
  ::setenv("OMPI_COMM_WORLD_SIZE", "3", 1);
  SubprocessJobRunnerOptions options;
  options.executable = "/bin/sh";
  options.leading_arguments = {"-c",
                               "r=\"$(dirname \"$2\")/result\"; mkdir -p \"$r\"; "
                               "echo \"{\\\"size\\\": \\\"${OMPI_COMM_WORLD_SIZE:-unset}\\\"}\" "
                               "> \"$r/result.json\"",
                               "sh"};
  SubprocessJobRunner runner(options);
  const JobRecord record = RunPlannedJob(plan, plan.jobs[0], runner);
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
  ASSERT_EQ(record.status, JobStatus::kOk) << record.message;
  const json result =
      json::parse(ReadWholeFile(plan.ResultDirectoryOf(plan.jobs[0]) / "result.json"));
  EXPECT_EQ(result["size"], "unset");
  fs::remove_all(out);
}

TEST(FileTail, KeepsTheEndFromALineBoundary) {
  const fs::path dir = FreshDirectory("tail");
  fs::create_directories(dir);
  std::ofstream(dir / "f.txt") << "first line\nsecond line\nthird\n";
  EXPECT_EQ(FileTail(dir / "f.txt", 14), "third\n");
  EXPECT_EQ(FileTail(dir / "f.txt", 1000), "first line\nsecond line\nthird\n");
  EXPECT_EQ(FileTail(dir / "missing.txt", 10), "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace frlq::batch
