// `frlq tune` (placeholder until its issue lands).
#include <iostream>

#include "cli/commands.h"

namespace frlq::cli {

void AddTuneCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand("tune", "(not yet implemented)");
  commands.push_back({app, [] {
                        std::cerr << "frlq tune: not implemented yet\n";
                        return kExitInternal;
                      }});
}

}  // namespace frlq::cli
