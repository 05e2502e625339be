// Fuzz target: a result folder's controller.json, what `frlq export RESULT_DIR` reads first
// (RunExport). The bytes are written as <folder>/controller.json of a folder that holds nothing
// else, so every accepted controller stops at the missing run context with an InputError; what
// the target checks is that no malformed controller.json escapes as anything but an InputError
// naming the folder.
#include <filesystem>

#include "export/export_run.h"
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = frlq::fuzz::WriteInputFile(data, size, "controller.json");
  frlq::ExportOptions options;
  options.result_directory = std::filesystem::path(file).parent_path().string();
  options.output_directory = options.result_directory + "_export_never_written";
  frlq::fuzz::ExpectLoadOrInputError(options.result_directory,
                                     [&] { (void)frlq::RunExport(options); });
  return 0;
}
