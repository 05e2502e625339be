// `frlq identify` (placeholder until its issue lands).
#include <iostream>

#include "cli/commands.h"

namespace frlq::cli {

void AddIdentifyCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand("identify", "(not yet implemented)");
  commands.push_back({app, [] {
                        std::cerr << "frlq identify: not implemented yet\n";
                        return kExitInternal;
                      }});
}

}  // namespace frlq::cli
