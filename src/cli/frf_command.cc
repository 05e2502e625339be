// `frlq frf CONFIG.yaml`: estimate a frequency response (H1, H2, closed-loop indirect, or exact
// per-period) with coherence and confidence discs from logged time series, and write frf.csv in
// the form `frlq identify` reads and report.html with its Bode plot (see frf/frf_config.h). Exit status 0; 1 when some bins had no
// excitation and were dropped (status no_excitation_at_some_bins; the result is written); 2 for
// bad input.
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/result_directory.h"
#include "frf/frf_config.h"

namespace frlq::cli {

void AddFrfCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "frf", "estimate a frequency response with coherence and confidence intervals from time logs");
  auto config_path = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app->add_option("config", *config_path, "frf config (YAML)")->required();
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  commands.push_back({app, [config_path, quiet] {
                        const frf::FrfConfig config = frf::LoadFrfConfig(*config_path);
                        const OutputLock output_lock = ReserveResultFolder(
                            config.output_directory, {config.config_path, "output_directory"});
                        // Sub-second for the shipped configs: one stage line.
                        ProgressLine line("frlq frf: ", {DefaultProgressLineStyle(*quiet)});
                        line.Stage("estimating the frequency response (" + config.config_path + ")");
                        const frf::FrfOutcome outcome = frf::RunFrf(config, InvocationCommandLine());
                        line.Finish();
                        std::cout << outcome.summary_text << "Results in " << outcome.result_directory
                                  << "/\n";
                        if (outcome.estimate.status != frf::FrfStatus::kOk) {
                          std::cerr << "frlq frf: status " << frf::ToString(outcome.estimate.status)
                                    << "\n";
                          return kExitResultFailed;
                        }
                        return kExitOk;
                      }});
}

}  // namespace frlq::cli
