// Fuzz target: a run config (LoadMainJobConfig), what `frlq run PROBLEM --config CONFIG` reads
// first.
#include "fuzz_harness.h"
#include "pipeline/main_job.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = frlq::fuzz::WriteInputFile(data, size, "run_config.yaml");
  frlq::fuzz::ExpectLoadOrInputError(
      path, [&] { (void)frlq::LoadMainJobConfig(path, "problems/iibm_axis1"); });
  return 0;
}
