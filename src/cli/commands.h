// Subcommands of the `frlq` program. Each lives in its own <name>_command.cc and registers
// itself on the root CLI11 app; main.cc runs the chosen one and maps errors to exit statuses.
//
// Exit statuses (documented in the README):
//   0  success (and, for tune/identify/run, the result's status is OK: spec met, fit converged)
//   1  the run completed but its result status is a failure (spec not met, not converged,
//      no stabilizing solution); the result files say which
//   2  bad input: a message names the file, key or line, value and expectation; also an output
//      path that is not a result folder, an output another run is writing (its lock is held),
//      and I/O errors ("cannot write PATH: No space left on device"); see docs/output_safety.md
//   3  internal error (a bug): please report it
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace frlq::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitResultFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternal = 3;

/// The full command line of this invocation, for provenance records.
const std::string& InvocationCommandLine();

void AddModelCommand(CLI::App& root, std::vector<Command>& commands);
void AddEvaluateCommand(CLI::App& root, std::vector<Command>& commands);
void AddTuneCommand(CLI::App& root, std::vector<Command>& commands);
void AddIdentifyCommand(CLI::App& root, std::vector<Command>& commands);
void AddRunCommand(CLI::App& root, std::vector<Command>& commands);
void AddBatchCommand(CLI::App& root, std::vector<Command>& commands);
void AddInitCommand(CLI::App& root, std::vector<Command>& commands);
void AddExciteCommand(CLI::App& root, std::vector<Command>& commands);
void AddFrfCommand(CLI::App& root, std::vector<Command>& commands);
void AddExportCommand(CLI::App& root, std::vector<Command>& commands);
void AddReportCommand(CLI::App& root, std::vector<Command>& commands);

}  // namespace frlq::cli
