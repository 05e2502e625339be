// Fuzz target: the spec of a problem (problems/<name>/spec.yaml).
#include "fuzz_harness.h"
#include "model/spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/spec.yaml";
  frlq::fuzz::ExpectLoadOrInputError(
      label, [&] { (void)frlq::LoadSpecString(frlq::fuzz::AsText(data, size), label); });
  return 0;
}
