// Fuzz target: a frequency-response CSV (ParseFrequencyData with the default, detected format),
// the data file of `frlq identify`.
#include "fuzz_harness.h"
#include "identify/frequency_data.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/frf.csv";
  frlq::fuzz::ExpectLoadOrInputError(
      label, [&] { (void)frlq::ParseFrequencyData(frlq::fuzz::AsText(data, size), label); });
  return 0;
}
