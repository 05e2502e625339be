// Fuzz target: the designs CSV of `frlq evaluate CONFIG --designs CSV` (LoadDesignsCsv).
//
// The loader is private to src/cli/evaluate_command.cc (anonymous namespace), so this target
// compiles that file into itself; evaluate_command.cc needs InvocationCommandLine() from main.cc,
// defined here instead.
#include "cli/evaluate_command.cc"  // NOLINT(bugprone-suspicious-include)
#include "fuzz_harness.h"

namespace frlq::cli {
const std::string& InvocationCommandLine() {
  static const std::string line = "frlq evaluate (fuzz)";
  return line;
}
}  // namespace frlq::cli

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = frlq::fuzz::WriteInputFile(data, size, "designs.csv");
  frlq::fuzz::ExpectLoadOrInputError(path, [&] { (void)frlq::cli::LoadDesignsCsv(path); });
  return 0;
}
