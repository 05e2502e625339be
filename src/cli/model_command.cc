// `frlq model` (placeholder until its issue lands).
#include <iostream>

#include "cli/commands.h"

namespace frlq::cli {

void AddModelCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand("model", "(not yet implemented)");
  commands.push_back({app, [] {
                        std::cerr << "frlq model: not implemented yet\n";
                        return kExitInternal;
                      }});
}

}  // namespace frlq::cli
