// `frlq evaluate` (placeholder until its issue lands).
#include <iostream>

#include "cli/commands.h"

namespace frlq::cli {

void AddEvaluateCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand("evaluate", "(not yet implemented)");
  commands.push_back({app, [] {
                        std::cerr << "frlq evaluate: not implemented yet\n";
                        return kExitInternal;
                      }});
}

}  // namespace frlq::cli
