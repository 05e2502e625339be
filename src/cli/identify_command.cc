// `frlq identify CONFIG.yaml`: fit named model parameters to frequency-response data and write
// results/<run>/ (see identify/identification_config.h for the config and the files written).
// Exit status 0 when the fit converged, 1 when it did not (the result is still written),
// 2 for bad input (mapped in main.cc from InputError).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "identify/identification_config.h"

namespace frlq::cli {

void AddIdentifyCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "identify", "fit model parameters (stiffness, friction, gain) to frequency-response data");
  auto config_path = std::make_shared<std::string>();
  app->add_option("config", *config_path, "identification config (YAML)")->required();
  commands.push_back({app, [config_path] {
                        const IdentificationConfig config = LoadIdentificationConfig(*config_path);
                        const IdentificationOutcome outcome =
                            RunIdentification(config, InvocationCommandLine());
                        std::cout << outcome.summary_text << "\nResults in "
                                  << outcome.result_directory << "/\n";
                        if (!outcome.fit.converged()) {
                          std::cerr << "frlq identify: the fit did not converge ("
                                    << outcome.fit.summary.message << ")\n";
                          return kExitResultFailed;
                        }
                        return kExitOk;
                      }});
}

}  // namespace frlq::cli
