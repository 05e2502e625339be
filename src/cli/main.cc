// The `frlq` command-line program: identify, tune, evaluate and report FRLQ designs.
#include <exception>
#include <iostream>

#include "cli/commands.h"
#include "cli/example_configs.h"
#include "core/input_error.h"
#include "core/provenance.h"

namespace frlq::cli {
namespace {
std::string g_command_line;
}
const std::string& InvocationCommandLine() { return g_command_line; }
}  // namespace frlq::cli

int main(int argc, char** argv) {
  using namespace frlq::cli;
  for (int i = 0; i < argc; ++i) g_command_line += (i ? " " : "") + std::string(argv[i]);

  CLI::App root{"frlq: optimization-based design and tuning of frequency-reshaped LQ controllers"};
  root.set_version_flag("--version", "frlq " + frlq::ToolVersion() + " (git " + frlq::GitCommit() +
                                         ", " + frlq::BuildType() + ")");
  root.require_subcommand(1);
  std::vector<Command> commands;
  AddModelCommand(root, commands);
  AddEvaluateCommand(root, commands);
  AddTuneCommand(root, commands);
  AddIdentifyCommand(root, commands);
  AddRunCommand(root, commands);
  AddBatchCommand(root, commands);
  AddInitCommand(root, commands);
  AddExciteCommand(root, commands);
  AddFrfCommand(root, commands);
  AddExportCommand(root, commands);
  AddReportCommand(root, commands);
  // `frlq <command> --example-config`: a commented example that loads (cli/example_configs.h).
  for (const auto& command : commands) {
    const std::string example = ExampleConfig(command.app->get_name());
    if (example.empty()) continue;
    command.app->add_flag_callback(
        "--example-config",
        [example] {
          std::cout << example;
          throw CLI::Success();
        },
        "print a commented example config (it loads when run from the source tree root) and exit");
  }

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = root.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    for (const auto& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const frlq::InputError& e) {
    std::cerr << "frlq: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "frlq: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
