// `frlq identify CONFIG.yaml`: fit named model parameters to frequency-response data and write
// the result folder (see identify/identification_config.h for the config and the files written).
// Exit status 0 when the optimizer converged AND the model explains the data with no parameter
// at a bound (status ok); 1 otherwise (status no_convergence, fit_inadequate, at_bound or
// failure; the result is still written); 2 for bad input (mapped in main.cc from InputError).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/result_directory.h"
#include "identify/identification_config.h"

namespace frlq::cli {

void AddIdentifyCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "identify", "fit model parameters (stiffness, friction, gain) to frequency-response data");
  auto config_path = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app->add_option("config", *config_path, "identification config (YAML)")->required();
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  commands.push_back({app, [config_path, quiet] {
                        IdentificationConfig config = LoadIdentificationConfig(*config_path);
                        // Refuse a bad output path and lock it before any computation.
                        const OutputLock output_lock = ReserveResultFolder(
                            config.output_directory, {config.config_path, "output_directory"});
                        ProgressLine line("frlq identify: ", {DefaultProgressLineStyle(*quiet)});
                        if (line.enabled()) {
                          // A line per start and stage; Ceres iterations in between, throttled.
                          config.fit.progress = [&line, stage = FitProgress::Stage::kSearch,
                                                 start = -1](const FitProgress& p) mutable {
                            const std::string text = FormatFitProgress(p);
                            if (p.stage != stage || p.start != start) {
                              stage = p.stage;
                              start = p.start;
                              line.Stage(text);
                            } else {
                              line.Update(text);
                            }
                          };
                        }
                        line.Stage("fitting " + std::to_string(config.parameters.size()) +
                                   " parameters to " + config.data_file);
                        const IdentificationOutcome outcome =
                            RunIdentification(config, InvocationCommandLine());
                        line.Finish();
                        std::cout << outcome.summary_text << "\nResults in "
                                  << outcome.result_directory << "/\n";
                        const FrequencyFitResult& fit = outcome.fit;
                        if (!fit.converged()) {
                          std::cerr << "frlq identify: the fit did not converge ("
                                    << fit.summary.message << ")\n";
                          return kExitResultFailed;
                        }
                        if (!fit.ok()) {
                          std::cerr << "frlq identify: status " << ToString(fit.status);
                          for (const auto& name : fit.at_bound_parameters) {
                            std::cerr << (&name == &fit.at_bound_parameters.front()
                                              ? " (at_bound: "
                                              : ", ")
                                      << name;
                          }
                          if (!fit.at_bound_parameters.empty()) std::cerr << ")";
                          std::cerr << "; " << fit.adequacy.description << "\n";
                          return kExitResultFailed;
                        }
                        return kExitOk;
                      }});
}

}  // namespace frlq::cli
