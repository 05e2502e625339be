// Fuzz target: a tune config (LoadTuningConfigString), what `frlq tune CONFIG` reads first.
#include "fuzz_harness.h"
#include "tune/tuning_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/tune_config.yaml";
  frlq::fuzz::ExpectLoadOrInputError(
      label, [&] { (void)frlq::LoadTuningConfigString(frlq::fuzz::AsText(data, size), label); });
  return 0;
}
