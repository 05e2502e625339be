// Fuzz target: a designs CSV (`frlq evaluate --designs FILE`), read by LoadDesignsCsv
// (src/pipeline/evaluation_config.h).
#include "fuzz_harness.h"
#include "pipeline/evaluation_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = frlq::fuzz::WriteInputFile(data, size, "designs.csv");
  frlq::fuzz::ExpectLoadOrInputError(path, [&] { (void)frlq::LoadDesignsCsv(path); });
  return 0;
}
