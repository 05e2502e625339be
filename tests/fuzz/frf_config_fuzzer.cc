// Fuzz target: an FRF-estimation config (frf::ParseFrfConfig), what `frlq frf CONFIG` reads
// first.
#include "frf/frf_config.h"
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/frf_config.yaml";
  frlq::fuzz::ExpectLoadOrInputError(
      label, [&] { (void)frlq::frf::ParseFrfConfig(frlq::fuzz::AsText(data, size), label); });
  return 0;
}
