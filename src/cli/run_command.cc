// `frlq run PROBLEM_DIR`: the main job (identify -> tune -> evaluate -> report).
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/input_error.h"
#include "pipeline/main_job.h"

namespace frlq::cli {

void AddRunCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "run",
      "Main job: identify the calibrated model from the shipped data, tune FRLQ and PD on "
      "it, evaluate the tuned and reference designs, write the spec-compliance report");
  auto problem = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app->add_option("problem", *problem, "problem directory (problems/<name>)")->required();
  app->add_option("--config", *config, "run config (default: configs/run_<problem name>.yaml)");
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  commands.push_back(
      {app, [problem, config, quiet] {
         std::string path = *config;
         if (path.empty()) {
           path = "configs/run_" +
                  std::filesystem::path(*problem).lexically_normal().filename().string() + ".yaml";
         }
         std::error_code error;  // error_code overload: a refused name is bad input
         if (!std::filesystem::exists(path, error)) {
           throw InputError(
               path, "", "",
               "a run config for problem " + *problem + " (pass --config or create this file)");
         }
         const MainJobConfig job = LoadMainJobConfig(path, *problem);
         // One line per step ("[2/4] tune 1/2: ..."), the step's fit or optimizer in between.
         ProgressLine line("frlq run: ", {DefaultProgressLineStyle(*quiet)});
         MainJobProgress progress;
         if (line.enabled()) {
           auto step = std::make_shared<std::string>();
           progress.stage = [&line, step](const std::string& text) {
             *step = text.substr(0, text.find(':'));
             line.Stage(text);
           };
           progress.fit = [&line, step](const FitProgress& p) {
             line.Update(*step + ": " + FormatFitProgress(p));
           };
           progress.tune = [&line, step](const ProgressReport& p) {
             line.Update(*step + ": " + FormatProgressLine(p));
           };
         }
         const MainJobOutcome outcome = RunMainJob(job, InvocationCommandLine(), progress);
         line.Finish();
         std::cout << outcome.summary;
         if (outcome.status != MainJobStatus::kCompleted) {
           std::cout << "frlq run: stopped (" << ToString(outcome.status) << "): "
                     << outcome.message << "\n";
           return kExitResultFailed;
         }
         std::cout << "frlq run: report written to " << outcome.report_path << "\n";
         return outcome.fit_converged && outcome.all_specs_met ? kExitOk : kExitResultFailed;
       }});
}

}  // namespace frlq::cli
