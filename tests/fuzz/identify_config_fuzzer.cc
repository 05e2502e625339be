// Fuzz target: an identify config (ParseIdentificationConfig), what `frlq identify CONFIG` reads
// first.
#include "fuzz_harness.h"
#include "identify/identification_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/identify_config.yaml";
  frlq::fuzz::ExpectLoadOrInputError(
      label, [&] { (void)frlq::ParseIdentificationConfig(frlq::fuzz::AsText(data, size), label); });
  return 0;
}
