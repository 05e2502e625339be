// `frlq batch` (placeholder until its issue lands).
#include <iostream>

#include "cli/commands.h"

namespace frlq::cli {

void AddBatchCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand("batch", "(not yet implemented)");
  commands.push_back({app, [] {
                        std::cerr << "frlq batch: not implemented yet\n";
                        return kExitInternal;
                      }});
}

}  // namespace frlq::cli
