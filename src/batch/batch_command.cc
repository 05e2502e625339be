#include "batch/batch_command.h"

#include <unistd.h>

#include <filesystem>
#include <set>
#include <thread>

#include "batch/batch_outputs.h"
#include "batch/mpi_batch.h"
#include "batch/yaml_override.h"
#include "core/input_error.h"
#include "core/result_directory.h"

namespace frlq::batch {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitSomeJobNotOk = 1;
constexpr int kExitBadInput = 2;

int ExitStatus(const BatchSummary& summary) {
  return summary.AllOk() ? kExitOk : kExitSomeJobNotOk;
}

void PrintDryRun(const BatchPlan& plan, const ResumeState& state, std::ostream& out) {
  out << "batch " << plan.spec.batch_name << ": " << plan.jobs.size() << " "
      << JobKindName(plan.spec.kind) << " jobs, " << state.pending.size() << " to run, "
      << plan.jobs.size() - state.pending.size() << " finished earlier\n";
  for (const PlannedJob& job : plan.jobs) {
    const auto& reused = state.reused[static_cast<std::size_t>(job.index)];
    out << (reused ? "  done " : "  run  ") << job.id << "  base_config=" << job.base_config;
    for (std::size_t c = 1; c < plan.parameter_columns.size(); ++c) {
      if (!job.parameter_values[c].empty()) {
        out << "  " << plan.parameter_columns[c] << "=" << job.parameter_values[c];
      }
    }
    out << "\n";
  }
}

// Text of a job's overrides for messages: "sweep optimizer.sed = 2, models.x = [0]".
std::string DescribeOverrides(const PlannedJob& job) {
  std::string text;
  for (const Override& o : job.overrides) {
    text += (text.empty() ? "" : ", ") + o.path + " = " + FlowText(o.value);
  }
  return text.empty() ? "no overrides" : "overrides " + text;
}

// Every job that will run, checked before anything is written (see RunBatchCommand).
void ValidateJobs(const BatchPlan& plan, const ResumeState& state,
                  const BatchCommandOptions& options) {
  std::error_code error;
  std::set<std::string> checked;  // few distinct base configs: two stats each, not per job
  for (const PlannedJob& job : plan.jobs) {
    if (!checked.insert(job.base_config).second) continue;
    if (std::filesystem::equivalent(job.base_config, plan.spec.file, error)) {
      throw InputError(plan.spec.file, "base_config", job.base_config,
                       "a " + JobKindName(plan.spec.kind) +
                           " config, not the batch file itself (job " + job.id + ")");
    }
  }
  if (!options.validate_job_config || !options.job_executable.empty()) return;
  for (int index : state.pending) {
    const PlannedJob& job = plan.jobs[static_cast<std::size_t>(index)];
    try {
      options.validate_job_config(plan.spec.kind, job.config_text, job.base_config);
    } catch (const InputError& e) {
      throw InputError(plan.spec.file, "", "",
                       "a valid " + JobKindName(plan.spec.kind) + " config for every job, but job " +
                           job.id + " (base_config " + job.base_config + ", " +
                           DescribeOverrides(job) + ") gives: " + e.what());
    }
  }
}

// The batch folder's lock, after checking the jobs; then the folder is marked as frlq's and
// temporary files of killed runs are removed.
OutputLock ReserveBatchFolder(const BatchPlan& plan, const ResumeState& state,
                              const BatchCommandOptions& options) {
  const OutputSource source{plan.spec.file, "output_directory"};
  CheckResultFolderPath(plan.OutputDirectory(), source);
  ValidateJobs(plan, state, options);
  OutputLock lock = ReserveResultFolder(plan.OutputDirectory(), source);
  EnsureResultMarker(plan.OutputDirectory());
  RemoveStaleTemporaryFiles(plan.OutputDirectory());
  // Only a job that will run can have temporary files of a killed run in its folder: a job is
  // finished only after its job.json was renamed into place, the last file it writes, and a
  // rerun removes that record before writing anything. So the finished jobs' folders (9,999 of
  // 10,000 on a resume) are not listed.
  for (int index : state.pending) {
    const std::filesystem::path folder = plan.JobDirectory(plan.jobs[static_cast<std::size_t>(index)]);
    std::error_code error;
    if (std::filesystem::is_directory(folder, error)) RemoveStaleTemporaryFiles(folder);
  }
  return lock;
}

ProgressOptions DefaultProgress() {
  ProgressOptions progress;
  progress.style = ::isatty(STDERR_FILENO) ? ProgressStyle::kTerminal : ProgressStyle::kLog;
  return progress;
}

}  // namespace

bool BatchCommandOptions::IsValid(std::string* error) const {
  if (batch_file.empty()) {
    if (error) *error = "batch_file: empty; expected a batch YAML file";
    return false;
  }
  if (parallel_jobs < 0) {
    if (error) *error = "--jobs " + std::to_string(parallel_jobs) + ": expected >= 1";
    return false;
  }
  if (coordinator_jobs < -1) {
    if (error) {
      *error = "--coordinator-jobs " + std::to_string(coordinator_jobs) +
               ": expected >= 0 (or -1: automatic)";
    }
    return false;
  }
  return true;
}

int RunBatchCommand(const BatchCommandOptions& options, std::ostream& out, std::ostream& err) {
  std::string error;
  if (!options.IsValid(&error)) {
    err << "frlq batch: " << error << "\n";
    return kExitBadInput;
  }
  const MpiLaunch launch = DetectMpiLaunch();
  if (launch.under_mpirun && launch.world_size > 1 && !MpiSupportBuilt()) {
    if (launch.world_rank == 0) {
      err << "frlq batch: started by mpirun with " << launch.world_size
          << " processes, but this frlq was built without MPI support (configure with "
             "-DFRLQ_WITH_MPI=ON and libopenmpi-dev installed), so every process would run the "
             "whole batch. Run `frlq batch` without mpirun, or rebuild with MPI.\n";
    }
    return kExitBadInput;
  }

  // Every rank plans: the plan is deterministic in the batch file and the base configs.
  BatchPlan plan = PlanBatch(LoadBatchSpec(options.batch_file));
  SubprocessJobRunnerOptions runner_options;
  runner_options.executable =
      options.job_executable.empty() ? CurrentExecutablePath() : options.job_executable;
  SubprocessJobRunner runner(runner_options);

  if (options.dry_run) {
    const ResumeState state = ScanFinishedJobs(plan, options.failed_jobs);
    GenerateConfigs(plan, state.pending);
    CheckResultFolderPath(plan.OutputDirectory(), {plan.spec.file, "output_directory"});
    ValidateJobs(plan, state, options);
    if (launch.world_rank == 0) PrintDryRun(plan, state, out);
    return kExitOk;
  }
  StopJobsOnTerminationSignals();

  if (launch.under_mpirun && MpiSupportBuilt()) {
    // Only the coordinator writes the batch folder and holds its lock; every rank checks the
    // jobs (deterministically the same), so bad input stops every rank alike.
    OutputLock batch_lock;
    const ResumeState state = ScanFinishedJobs(plan, options.failed_jobs);
    // The configs of the jobs that will run, made before anything is written (an invalid
    // override path stops every rank here).
    GenerateConfigs(plan, state.pending);
    if (launch.world_rank == 0) {
      batch_lock = ReserveBatchFolder(plan, state, options);
    } else {
      ValidateJobs(plan, state, options);
    }
    MpiSession session;
    MpiRunOptions mpi_options;
    mpi_options.parallel_jobs_per_rank = options.parallel_jobs > 0 ? options.parallel_jobs : 1;
    mpi_options.coordinator_jobs = options.coordinator_jobs;
    mpi_options.failed_jobs = options.failed_jobs;
    mpi_options.progress = DefaultProgress();
    const std::optional<BatchSummary> summary = RunBatchWithMpi(session, plan, mpi_options, runner);
    int status = kExitOk;
    if (summary) {
      WriteBatchOutputs(plan, *summary, options.command_line);
      err << summary->FullReport();
      out << "batch " << plan.spec.batch_name << ": " << summary->BriefReport() << "; "
          << (plan.OutputDirectory() / "summary.csv").string() << "\n";
      status = ExitStatus(*summary);
    }
    // Every rank exits with the coordinator's status, so mpirun's status is the batch's.
    return session.BroadcastFromCoordinator(status);
  }

  LocalRunOptions local;
  local.parallel_jobs = options.parallel_jobs > 0
                            ? options.parallel_jobs
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ResumeState state = ScanFinishedJobs(plan, options.failed_jobs);
  GenerateConfigs(plan, state.pending);  // before anything is written: may throw InputError
  const OutputLock batch_lock = ReserveBatchFolder(plan, state, options);
  ProgressReporter progress(static_cast<int>(plan.jobs.size()),
                            static_cast<int>(plan.jobs.size() - state.pending.size()), err,
                            DefaultProgress());
  const BatchSummary summary = RunBatchLocally(plan, std::move(state), local, runner, &progress);
  WriteBatchOutputs(plan, summary, options.command_line);
  err << summary.FullReport();
  out << "batch " << plan.spec.batch_name << ": " << summary.BriefReport() << "; "
      << (plan.OutputDirectory() / "summary.csv").string() << "\n";
  return ExitStatus(summary);
}

}  // namespace frlq::batch
