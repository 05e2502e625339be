// `frlq tune CONFIG`: spec-driven tuning of FRLQ weights or PD gains (src/tune/).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "tune/tuning_run.h"

namespace frlq::cli {

void AddTuneCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "tune",
      "Search FRLQ weights (or PD gains) until the design meets the spec on the truth "
      "model(s); writes results/<run>/");
  auto config_path = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto verify = std::make_shared<long long>(0);
  app->add_option("config", *config_path, "tuning config (configs/tune_*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  CLI::Option* verify_option = app->add_option(
      "--verify", *verify,
      "N: sample the design space with N Latin-hypercube points against the optimum, and the "
      "landscape over two variables (the config's verification section, enabled with N samples)");
  commands.push_back(
      {app, [config_path, quiet, verify, verify_option] {
         TuningConfig config = LoadTuningConfig(*config_path);
         if (verify_option->count() > 0) EnableVerification(config, *verify);
         // Refuse a bad output path and lock it before any computation.
         const OutputLock output_lock =
             ReserveResultFolder(config.output_directory, {config.path, "output_directory"});
         TuningRunOptions options;
         ProgressLine line("frlq tune: ", {DefaultProgressLineStyle(*quiet)});
         if (line.enabled()) {
           // One progress line: iteration, best value so far, evaluations per second, time left.
           options.progress = [&line](const ProgressReport& report) {
             line.Update(FormatProgressLine(report));
           };
         }
         line.Stage("optimizing (" + config.path + ")");
         const TuningOutcome outcome = RunTuning(config, options);
         line.Stage(config.nonlinear.enabled ? "nonlinear verification and results"
                                             : "writing results");
         Provenance provenance = Provenance::Now(InvocationCommandLine(), config.path, config.text);
         provenance.seeds = {config.optimizer.seed};
         if (config.models.parameter_sample_count > 0) {
           provenance.seeds.push_back(config.models.parameter_sample_seed);
         }
         if (config.verification.enabled) provenance.seeds.push_back(config.verification.seed);
         WriteTuningResults(config, outcome, provenance);
         line.Finish();
         std::cout << "frlq tune: " << ToString(outcome.status) << " — " << outcome.message << "\n"
                   << FormatTuningTable(outcome) << outcome.summary.BriefReport() << "\n";
         if (outcome.verification) {
           std::cout << "verification: " << outcome.verification->BriefReport() << "\n";
         }
         for (const std::string& w : outcome.warnings) std::cout << "warning: " << w << "\n";
         std::cout << "results: " << config.output_directory << "/\n";
         return outcome.spec_met() ? kExitOk : kExitResultFailed;
       }});
}

}  // namespace frlq::cli
