// Fuzz target: an excitation config (frf::ParseExciteConfig), what `frlq excite CONFIG` reads
// first.
#include "frf/excite_config.h"
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/excite_config.yaml";
  frlq::fuzz::ExpectLoadOrInputError(label, [&] {
    (void)frlq::frf::ParseExciteConfig(frlq::fuzz::AsText(data, size), label);
  });
  return 0;
}
