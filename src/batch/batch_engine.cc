#include "batch/batch_engine.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "core/input_error.h"
#include "core/result_directory.h"

namespace frlq::batch {
namespace fs = std::filesystem;

namespace {

// Whether `record` was made from the config `job` would run now. Equal config keys mean equal
// config texts, so the text is made only when the keys differ (a record of an older version
// without a key, a base config edited or an override changed): the job is then reused exactly
// when the text is the same as the one that ran (an edit of a comment in the base config
// changes the key, not the text), as resumes did before the key.
bool SameConfig(const BatchPlan& plan, const PlannedJob& job, const JobRecord& record) {
  if (!record.config_key.empty() && record.config_key == job.config_key) return true;
  if (!job.config_hash.empty()) return record.config_hash == job.config_hash;
  try {
    return record.config_hash == StableHash(ConfigTextOf(plan, job));
  } catch (const InputError&) {
    return false;  // no valid config now: it runs, and GenerateConfigs reports why
  }
}

// The jobs folder, opened once for the scan (closed when done); -1 when it cannot be opened (a
// new batch: nothing finished).
class JobsFolder {
 public:
  explicit JobsFolder(const fs::path& path)
      : fd_(::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {}
  ~JobsFolder() {
    if (fd_ >= 0) ::close(fd_);
  }
  JobsFolder(const JobsFolder&) = delete;
  JobsFolder& operator=(const JobsFolder&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

ResumeState ScanFinishedJobs(const BatchPlan& plan, FailedJobPolicy policy) {
  ResumeState state;
  state.reused.resize(plan.jobs.size());
  // Paths relative to the jobs folder (plan.RecordPath and ResultDirectoryOf are below it): the
  // kernel resolves two components per file instead of the whole path, and no fs::path is made.
  const JobsFolder jobs(plan.OutputDirectory() / "jobs");
  std::string relative;
  for (const PlannedJob& job : plan.jobs) {
    std::optional<JobRecord> record;
    if (jobs.fd() >= 0) {
      relative.assign(job.id).append("/job.json");
      record = ReadJobRecordAt(jobs.fd(), relative.c_str());
    }
    bool finished = false;
    if (record && record->id == job.id && SameConfig(plan, job, *record)) {
      switch (record->status) {
        case JobStatus::kOk:
        case JobStatus::kSpecNotMet: {
          relative.assign(job.id).append("/result");
          struct stat status;
          finished = ::fstatat(jobs.fd(), relative.c_str(), &status, 0) == 0 &&
                     S_ISDIR(status.st_mode);
          break;
        }
        case JobStatus::kFailed:
          finished = policy == FailedJobPolicy::kKeep;
          break;
      }
    }
    if (finished) {
      record->reused = true;
      record->index = job.index;
      // job.json holds the summary values; the result file is read again only when they were
      // taken from other columns (the batch file changed) or by a version that did not say.
      if (!SummaryValuesMatch(*record, plan)) {
        record->summary_values =
            ExtractSummaryValues(plan.ResultJsonPath(job), plan.spec.summary_columns);
        record->summary_file = plan.spec.result_file;
        record->summary_pointers.clear();
        for (const auto& column : plan.spec.summary_columns) {
          record->summary_pointers.push_back(column.json_pointer);
        }
      }
      state.reused[static_cast<std::size_t>(job.index)] = std::move(record);
    } else {
      state.pending.push_back(job.index);
    }
  }
  return state;
}

JobRecord RunPlannedJob(const BatchPlan& plan, const PlannedJob& job, JobRunner& runner) {
  const fs::path job_directory = plan.JobDirectory(job);
  JobOutcome outcome;
  try {
    fs::create_directories(job_directory);
    // A stale record must not outlive a rerun that is killed half-way.
    std::error_code ignored;
    fs::remove(plan.RecordPath(job), ignored);
    WriteFileAtomically(plan.ConfigPath(job), ConfigTextOf(plan, job));
    JobRequest request{job.id, plan.spec.kind, plan.ConfigPath(job), job_directory,
                       plan.ResultDirectoryOf(job)};
    outcome = runner.Run(request);
  } catch (const std::exception& e) {
    outcome.launched = false;
    outcome.stderr_tail = std::string("batch could not run the job: ") + e.what();
  }
  JobRecord record =
      MakeJobRecord(plan, job, outcome, fs::is_directory(plan.ResultDirectoryOf(job)));
  record.summary_values = ExtractSummaryValues(plan.ResultJsonPath(job), plan.spec.summary_columns);
  try {
    WriteJobRecord(plan.RecordPath(job), record);
  } catch (const std::exception& e) {
    record.status = JobStatus::kFailed;
    record.message = std::string("cannot write job.json: ") + e.what() + "\n" + record.message;
  }
  return record;
}

void CountRecords(BatchSummary& summary) {
  summary.ran = summary.reused = summary.ok = summary.spec_not_met = summary.failed = 0;
  for (const auto& r : summary.records) {
    (r.reused ? summary.reused : summary.ran) += 1;
    switch (r.status) {
      case JobStatus::kOk:
        ++summary.ok;
        break;
      case JobStatus::kSpecNotMet:
        ++summary.spec_not_met;
        break;
      case JobStatus::kFailed:
        ++summary.failed;
        break;
    }
  }
}

std::string BatchSummary::BriefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "%zu jobs: %d ok, %d spec not met, %d failed (%d run, %d reused) in %.1f s, %s, "
                "%d process%s x %d parallel",
                records.size(), ok, spec_not_met, failed, ran, reused, wall_time_s, mode.c_str(),
                processes, processes == 1 ? "" : "es", parallel_jobs_per_process);
  std::string text = buffer;
  if (mode == "mpi" && coordinator_jobs == 0) text += ", rank 0 coordinating only";
  return text;
}

std::string BatchSummary::FullReport() const {
  std::string out = BriefReport() + "\n";
  for (const auto& r : records) {
    if (r.status == JobStatus::kOk) continue;
    std::string first_line = r.message;
    // The last non-empty line of stderr is usually the error message.
    while (!first_line.empty() && first_line.back() == '\n') first_line.pop_back();
    const auto newline = first_line.rfind('\n');
    if (newline != std::string::npos) first_line = first_line.substr(newline + 1);
    out += "  " + r.id + ": " + JobStatusName(r.status) + " (exit " + std::to_string(r.exit_code) +
           (r.signal ? ", signal " + std::to_string(r.signal) : "") + ")" +
           (first_line.empty() ? "" : ": " + first_line) + "\n";
  }
  return out;
}

bool LocalRunOptions::IsValid(std::string* error) const {
  if (parallel_jobs < 1) {
    if (error) *error = "parallel_jobs = " + std::to_string(parallel_jobs) + ": expected >= 1";
    return false;
  }
  return true;
}

BatchSummary RunBatchLocally(const BatchPlan& plan, ResumeState state,
                             const LocalRunOptions& options, JobRunner& runner,
                             ProgressReporter* progress) {
  std::string error;
  Require(options.IsValid(&error), "LocalRunOptions: " + error);
  Require(state.reused.size() == plan.jobs.size(), "RunBatchLocally: state of another plan");
  const auto start = std::chrono::steady_clock::now();

  BatchSummary summary;
  summary.records.resize(plan.jobs.size());
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    if (state.reused[i]) summary.records[i] = std::move(*state.reused[i]);
  }
  std::atomic<std::size_t> next{0};
  std::mutex records_mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t position = next.fetch_add(1);
      if (position >= state.pending.size()) return;
      const PlannedJob& job = plan.jobs[static_cast<std::size_t>(state.pending[position])];
      JobRecord record = RunPlannedJob(plan, job, runner);
      const bool failed = record.status == JobStatus::kFailed;
      {
        std::lock_guard<std::mutex> lock(records_mutex);
        summary.records[static_cast<std::size_t>(job.index)] = std::move(record);
      }
      if (progress) progress->JobFinished(failed);
    }
  };
  const int threads = std::min<int>(options.parallel_jobs,
                                    std::max<int>(1, static_cast<int>(state.pending.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& thread : pool) thread.join();
  if (progress) progress->Finish();

  summary.mode = "local";
  summary.processes = 1;
  summary.parallel_jobs_per_process = options.parallel_jobs;
  summary.coordinator_jobs = options.parallel_jobs;
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CountRecords(summary);
  return summary;
}

}  // namespace frlq::batch
