// Fuzz target: the design models of a problem (problems/<name>/design_model.yaml).
#include "fuzz_harness.h"
#include "model/design_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/design_model.yaml";
  frlq::fuzz::ExpectLoadOrInputError(
      label, [&] { (void)frlq::LoadDesignModelsString(frlq::fuzz::AsText(data, size), label); });
  return 0;
}
