// `frlq batch FILE`: the whole command (plan, local or MPI run, outputs) behind the CLI.
#pragma once

#include <functional>
#include <ostream>
#include <string>

#include "batch/batch_engine.h"

namespace frlq::batch {

struct BatchCommandOptions {
  std::string batch_file;
  /// Concurrent jobs: locally (0: std::thread::hardware_concurrency()), or per rank under mpirun
  /// (0: 1 per rank). >= 0.
  int parallel_jobs = 0;
  /// Under mpirun: jobs rank 0 runs itself besides coordinating (MpiRunOptions::coordinator_jobs:
  /// -1 automatic, 0 coordinate only). Ignored locally. >= -1.
  int coordinator_jobs = -1;
  FailedJobPolicy failed_jobs = FailedJobPolicy::kRetry;
  /// List the jobs and whether each would run, write nothing.
  bool dry_run = false;
  /// Program that runs each job as `<program> <kind> <config> --quiet`; empty: this program
  /// (/proc/self/exe). For tests and for running the jobs with another frlq build.
  std::string job_executable;
  /// Recorded in batch.json and the report.
  std::string command_line;
  /// Checks one generated job config as the job's subcommand would load it (text, and the base
  /// config's path for messages); throws InputError. Called for every job that will run, before
  /// the first job runs and before the batch folder is touched, unless job_executable is set (a
  /// test double need not read real configs). Empty: no check.
  std::function<void(JobKind kind, const std::string& config_text, const std::string& label)>
      validate_job_config;

  bool IsValid(std::string* error) const;
};

/// Runs the command and returns the exit status: 0 every job ok, 1 some job failed or did not
/// meet its spec, 2 bad batch file or options (message on `err`). Before any job runs and before
/// anything in the batch folder changes: the batch file, every base config and every job config
/// that will run are checked (a base config that is the batch file itself, an unknown key, a
/// typo in a sweep path are InputError), and the batch folder is checked
/// (ReserveResultFolder: new, or frlq's own) and locked for the whole run, so a second batch on
/// the same folder fails at once and no job ever runs twice at once. Termination signals stop
/// the running jobs (StopJobsOnTerminationSignals). Under mpirun (Open MPI
/// environment) with MPI support built, runs distributed (see mpi_batch.h); an mpirun launch with
/// more than one process of a build without MPI fails with status 2 and a message saying so.
/// Throws InputError for a bad batch file (the CLI maps it to 2) and std::exception for internal
/// errors.
int RunBatchCommand(const BatchCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace frlq::batch
