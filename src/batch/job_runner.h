// How one job is executed. The engine only talks to a JobRunner, so unit tests run in-process
// with a fake runner, and the product runs each job as a subprocess of the frlq program
// (failure isolation: a crashing job cannot take the batch down; no shared process state such
// as NLopt's global random number generator).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "batch/batch_spec.h"

namespace frlq::batch {

struct JobRequest {
  std::string id;
  JobKind kind = JobKind::kEvaluate;
  std::filesystem::path config_path;       ///< the generated config.yaml
  std::filesystem::path job_directory;     ///< where stdout.txt / stderr.txt go
  std::filesystem::path result_directory;  ///< the config's output_directory
};

/// What happened to one job process.
struct JobOutcome {
  bool launched = false;     ///< false: the process could not be started (see message)
  int exit_code = -1;        ///< exit status when the process exited normally, else -1
  int signal = 0;            ///< terminating signal number when killed by a signal, else 0
  std::string stderr_tail;   ///< last bytes of the job's standard error (or a launch error)
  double wall_time_s = 0.0;  ///< wall-clock duration, seconds
};

/// Runs jobs. Implementations must be safe to call from several threads at once.
class JobRunner {
 public:
  virtual ~JobRunner() = default;
  virtual JobOutcome Run(const JobRequest& request) = 0;
};

struct SubprocessJobRunnerOptions {
  /// Program to start; the command line is executable, leading_arguments..., kind, config path.
  std::string executable;
  /// Arguments before the subcommand (e.g. {"-c", "script", "sh"} for a /bin/sh test double).
  std::vector<std::string> leading_arguments;
  /// Bytes of the end of stderr kept in job.json; 1..1e6. 4000 holds a typical error message
  /// with its context without bloating batch.json for large batches.
  std::size_t stderr_tail_bytes = 4000;

  bool IsValid(std::string* error) const;
};

/// Starts each job with clone(CLONE_VM | CLONE_VFORK) + exec, i.e. without copying the batch's
/// memory map (stdin /dev/null, stdout and stderr to files in the job directory, the environment
/// of this process at construction minus the MPI launcher variables OMPI_* / PMIX_*, so a job
/// never mistakes itself for an MPI rank) and waits for it. Each job runs in its own process group
/// and gets PR_SET_PDEATHSIG = SIGKILL, so it dies with the batch even when the batch is killed
/// with SIGKILL; when it exits, whatever it left in its process group is killed too. Throws
/// ContractError for invalid options.
class SubprocessJobRunner : public JobRunner {
 public:
  explicit SubprocessJobRunner(SubprocessJobRunnerOptions options);
  JobOutcome Run(const JobRequest& request) override;

 private:
  SubprocessJobRunnerOptions options_;
  std::vector<std::string> environment_;  ///< "NAME=value" entries passed to every job
};

/// Sends `signal` to the process group of every job this process is running (async-signal-safe).
void SignalRunningJobs(int signal);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that send SIGTERM to every running job's
/// process group and then end this process with the same signal (jobs run in their own process
/// groups, so a terminal's Ctrl-C reaches only the batch, which passes it on).
void StopJobsOnTerminationSignals();

/// Absolute path of the running program (/proc/self/exe); throws std::runtime_error if unknown.
std::string CurrentExecutablePath();

/// Last `max_bytes` bytes of a file ("" when it cannot be read), starting at a line boundary
/// when one is within the kept bytes.
std::string FileTail(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace frlq::batch
