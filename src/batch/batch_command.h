// `frlq batch FILE`: the whole command (plan, local or MPI run, outputs) behind the CLI.
#pragma once

#include <ostream>
#include <string>

#include "batch/batch_engine.h"

namespace frlq::batch {

struct BatchCommandOptions {
  std::string batch_file;
  /// Concurrent jobs: locally (0: std::thread::hardware_concurrency()), or per rank under mpirun
  /// (0: 1 per rank). >= 0.
  int parallel_jobs = 0;
  FailedJobPolicy failed_jobs = FailedJobPolicy::kRetry;
  /// List the jobs and whether each would run, write nothing.
  bool dry_run = false;
  /// Program that runs each job as `<program> <kind> <config>`; empty: this program
  /// (/proc/self/exe). For tests and for running the jobs with another frlq build.
  std::string job_executable;
  /// Recorded in batch.json and the report.
  std::string command_line;

  bool IsValid(std::string* error) const;
};

/// Runs the command and returns the exit status: 0 every job ok, 1 some job failed or did not
/// meet its spec, 2 bad batch file or options (message on `err`). Under mpirun (Open MPI
/// environment) with MPI support built, runs distributed (see mpi_batch.h); an mpirun launch with
/// more than one process of a build without MPI fails with status 2 and a message saying so.
/// Throws InputError for a bad batch file (the CLI maps it to 2) and std::exception for internal
/// errors.
int RunBatchCommand(const BatchCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace frlq::batch
