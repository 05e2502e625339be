// `frlq run` (placeholder until its issue lands).
#include <iostream>

#include "cli/commands.h"

namespace frlq::cli {

void AddRunCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand("run", "(not yet implemented)");
  commands.push_back({app, [] {
                        std::cerr << "frlq run: not implemented yet\n";
                        return kExitInternal;
                      }});
}

}  // namespace frlq::cli
