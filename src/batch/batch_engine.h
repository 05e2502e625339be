// Running a planned batch: resume (skip finished jobs), run the rest through a JobRunner on a
// pool of concurrent jobs, record each job, and summarize.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "batch/batch_plan.h"
#include "batch/job_record.h"
#include "batch/job_runner.h"
#include "batch/progress.h"

namespace frlq::batch {

/// What a rerun does with jobs recorded as failed.
enum class FailedJobPolicy {
  kRetry,  ///< run them again (default: a failure may have been transient or since fixed)
  kKeep,   ///< keep their failed record (--no-retry-failed)
};

struct ResumeState {
  /// Indices of the jobs to run, ascending.
  std::vector<int> pending;
  /// Per job (index): the record of an earlier run reused as is, or nullopt when it runs.
  std::vector<std::optional<JobRecord>> reused;
};

/// A job is finished, and skipped, when its job.json reads back with status ok or spec_not_met
/// (or failed under kKeep), was made from the same config and, unless failed, its result
/// directory exists. Same config: job.json's config_key equals the job's (no config text is
/// made), or else its config_hash equals the hash of the job's config text, made for this
/// comparison (records of versions without config_key, a base config edited without changing
/// the config, such as a comment). Reused records keep the summary_values of job.json when they were
/// taken from the batch's result_file and summary_columns (JobRecord::summary_pointers), and get
/// fresh ones from the result file otherwise (the columns changed since, or a record of an older
/// version): one file read per finished job, plus one stat of its result directory.
ResumeState ScanFinishedJobs(const BatchPlan& plan, FailedJobPolicy policy);

/// Runs one job: writes config.yaml (atomically; ConfigTextOf), runs it, extracts the summary values and
/// writes job.json atomically. Never throws for a failing job; an exception of the runner is
/// recorded as a failed job too, so one job cannot stop the others.
JobRecord RunPlannedJob(const BatchPlan& plan, const PlannedJob& job, JobRunner& runner);

struct BatchSummary {
  std::vector<JobRecord> records;  ///< one per planned job, in index order
  int ran = 0;                     ///< jobs run by this invocation
  int reused = 0;                  ///< jobs skipped because an earlier run finished them
  int ok = 0;
  int spec_not_met = 0;
  int failed = 0;
  double wall_time_s = 0.0;    ///< of this invocation
  std::string mode = "local";  ///< "local" or "mpi"
  int processes = 1;           ///< MPI ranks (1 for local)
  int parallel_jobs_per_process = 1;
  /// Jobs the MPI coordinator (rank 0) ran at a time; 0: it only coordinated. Locally the same
  /// as parallel_jobs_per_process.
  int coordinator_jobs = 1;
  /// MPI: CPU seconds rank 0's coordinating thread spent on worker messages (receiving,
  /// decoding, storing a record, answering), its idle polling excluded: divided by the jobs run,
  /// what each dispatch costs the coordinator, hence the job rate it can sustain. 0 locally.
  double coordinator_message_cpu_s = 0.0;

  /// Every job ok.
  bool AllOk() const { return ok == static_cast<int>(records.size()); }
  /// "12 jobs: 10 ok, 1 spec not met, 1 failed (9 run, 3 reused) in 14.2 s, local, 1 process x 2
  /// parallel"; under MPI with a coordinate-only rank 0 ", rank 0 coordinating only" is added.
  std::string BriefReport() const;
  /// BriefReport plus one line per job that is not ok, with the start of its message.
  std::string FullReport() const;
};

/// Fills the counts of `summary` from its records.
void CountRecords(BatchSummary& summary);

struct LocalRunOptions {
  /// Concurrent jobs; >= 1.
  int parallel_jobs = 1;

  bool IsValid(std::string* error) const;
};

/// Runs `state.pending` (from ScanFinishedJobs) on `options.parallel_jobs` threads, each waiting
/// on one job at a time, and reuses `state.reused` (moved into the summary: pass the state with
/// std::move when it is not needed afterwards). `progress` may be null. Throws ContractError
/// for invalid options or a state of another plan.
BatchSummary RunBatchLocally(const BatchPlan& plan, ResumeState state,
                             const LocalRunOptions& options, JobRunner& runner,
                             ProgressReporter* progress);

}  // namespace frlq::batch
