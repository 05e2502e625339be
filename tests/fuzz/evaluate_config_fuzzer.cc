// Fuzz target: an evaluate config, read by the same loader as `frlq evaluate CONFIG`
// (LoadEvaluationConfig, src/pipeline/evaluation_config.h).
#include "fuzz_harness.h"
#include "pipeline/evaluation_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = frlq::fuzz::WriteInputFile(data, size, "evaluate_config.yaml");
  frlq::fuzz::ExpectLoadOrInputError(path, [&] { (void)frlq::LoadEvaluationConfig(path); });
  return 0;
}
