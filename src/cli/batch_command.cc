// `frlq batch FILE [--jobs N] [--coordinator-jobs N] [--no-retry-failed] [--dry-run] ...`.
#include "batch/batch_command.h"

#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "identify/identification_config.h"
#include "pipeline/evaluation_config.h"
#include "tune/tuning_config.h"

namespace frlq::cli {
namespace {

// Checks one generated job config with the loader of its subcommand (see
// BatchCommandOptions::validate_job_config).
void CheckJobConfig(frlq::batch::JobKind kind, const std::string& text, const std::string& label) {
  switch (kind) {
    case frlq::batch::JobKind::kTune:
      (void)LoadTuningConfigString(text, label);
      return;
    case frlq::batch::JobKind::kIdentify:
      (void)ParseIdentificationConfig(text, label);
      return;
    case frlq::batch::JobKind::kEvaluate:
      (void)LoadEvaluationConfigString(text, label);
      return;
  }
}

// `frlq batch --quiet`: the batch engine (src/batch/) writes its progress and the final report
// to one stream; the command keeps that stream and shows it only when the batch did not succeed
// (exit status != 0), each '\r'-redrawn line reduced to its last state.
void ReplayCollapsed(const std::string& text, std::ostream& out) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto redraw = line.rfind('\r');
    const std::string last = redraw == std::string::npos ? line : line.substr(redraw + 1);
    if (last.find_first_not_of(' ') != std::string::npos) out << last << "\n";
  }
}

}  // namespace

void AddBatchCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "batch",
      "Run many tune/evaluate/identify jobs from a batch file (sweeps, explicit jobs) on all "
      "local cores, or across hosts under mpirun; resumes a killed batch; writes summary.csv, "
      "batch.json and report.html");
  auto options = std::make_shared<frlq::batch::BatchCommandOptions>();
  auto no_retry = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  app->add_option("file", options->batch_file, "batch YAML file")->required();
  app->add_option("--jobs,-j", options->parallel_jobs,
                  "concurrent jobs (local default: all cores; under mpirun: per rank, default 1)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--coordinator-jobs", options->coordinator_jobs,
                  "under mpirun: jobs rank 0 runs itself besides coordinating (0: coordinate "
                  "only; default: as --jobs below 16 ranks, 0 from 16 ranks on)")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--no-retry-failed", *no_retry,
                "keep jobs recorded as failed by an earlier run instead of running them again");
  app->add_flag("--dry-run", options->dry_run, "list the jobs and which would run; write nothing");
  app->add_option("--job-executable", options->job_executable,
                  "program run as `<program> <kind> <config>` for each job (default: this frlq)");
  app->add_flag("--quiet", *quiet,
                "no progress or job report on stderr unless the batch fails (errors still print)");
  commands.push_back({app, [options, no_retry, quiet] {
                        options->failed_jobs = *no_retry ? frlq::batch::FailedJobPolicy::kKeep
                                                         : frlq::batch::FailedJobPolicy::kRetry;
                        options->command_line = InvocationCommandLine();
                        options->validate_job_config = CheckJobConfig;
                        if (!*quiet) {
                          return frlq::batch::RunBatchCommand(*options, std::cout, std::cerr);
                        }
                        std::ostringstream kept;
                        const int status =
                            frlq::batch::RunBatchCommand(*options, std::cout, kept);
                        if (status != kExitOk) ReplayCollapsed(kept.str(), std::cerr);
                        return status;
                      }});
}

}  // namespace frlq::cli
