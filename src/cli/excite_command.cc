// `frlq excite CONFIG.yaml`: design an excitation (multisine, chirp, PRBS) for a problem's command
// input within the spec's command limit and, with a `simulate` section, simulate the logged
// experiment (see frf/excite_config.h for the config and the files written). Exit status 0; 1
// when the simulated command saturated at the limit (the log is still written); 2 for bad input.
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/result_directory.h"
#include "frf/excite_config.h"

namespace frlq::cli {

void AddExciteCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "excite", "design an excitation (multisine, chirp, PRBS) and optionally simulate the logged experiment");
  auto config_path = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app->add_option("config", *config_path, "excite config (YAML)")->required();
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  commands.push_back({app, [config_path, quiet] {
                        const frf::ExciteConfig config = frf::LoadExciteConfig(*config_path);
                        const OutputLock output_lock = ReserveResultFolder(
                            config.output_directory, {config.config_path, "output_directory"});
                        // Sub-second for the shipped configs: one stage line.
                        ProgressLine line("frlq excite: ", {DefaultProgressLineStyle(*quiet)});
                        line.Stage("excitation design and simulation (" + config.config_path + ")");
                        const frf::ExciteOutcome outcome =
                            frf::RunExcite(config, InvocationCommandLine());
                        line.Finish();
                        std::cout << outcome.summary_text << "Results in " << outcome.result_directory
                                  << "/\n";
                        if (outcome.saturated_samples > 0) {
                          std::cerr << "frlq excite: the simulated command saturated on "
                                    << outcome.saturated_samples
                                    << " samples; lower the amplitude or the gains\n";
                          return kExitResultFailed;
                        }
                        return kExitOk;
                      }});
}

}  // namespace frlq::cli
