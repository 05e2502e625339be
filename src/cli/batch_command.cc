// `frlq batch FILE [--jobs N] [--no-retry-failed] [--dry-run] [--job-executable PATH]`.
#include "batch/batch_command.h"

#include <iostream>
#include <memory>

#include "cli/commands.h"

namespace frlq::cli {

void AddBatchCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "batch",
      "Run many tune/evaluate/identify jobs from a batch file (sweeps, explicit jobs) on all "
      "local cores, or across hosts under mpirun; resumes a killed batch; writes summary.csv, "
      "batch.json and report.html");
  auto options = std::make_shared<frlq::batch::BatchCommandOptions>();
  auto no_retry = std::make_shared<bool>(false);
  app->add_option("file", options->batch_file, "batch YAML file")->required();
  app->add_option("--jobs,-j", options->parallel_jobs,
                  "concurrent jobs (local default: all cores; under mpirun: per rank, default 1)")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--no-retry-failed", *no_retry,
                "keep jobs recorded as failed by an earlier run instead of running them again");
  app->add_flag("--dry-run", options->dry_run, "list the jobs and which would run; write nothing");
  app->add_option("--job-executable", options->job_executable,
                  "program run as `<program> <kind> <config>` for each job (default: this frlq)");
  commands.push_back({app, [options, no_retry] {
                        options->failed_jobs = *no_retry ? frlq::batch::FailedJobPolicy::kKeep
                                                         : frlq::batch::FailedJobPolicy::kRetry;
                        options->command_line = InvocationCommandLine();
                        return frlq::batch::RunBatchCommand(*options, std::cout, std::cerr);
                      }});
}

}  // namespace frlq::cli
