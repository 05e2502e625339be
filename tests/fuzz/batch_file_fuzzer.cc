// Fuzz target: a batch file, parsed (ParseBatchSpec) and planned (PlanBatch: base configs read,
// overrides applied, job ids made) as `frlq batch FILE` does before it runs any job. Relative
// base-config paths resolve against the working directory, the source tree (scripts/fuzz.sh and
// CTest run there), so the shipped configs/*.yaml are reachable.
#include "batch/batch_plan.h"
#include "batch/batch_spec.h"
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/batch.yaml";
  frlq::fuzz::ExpectLoadOrInputError(label, [&] {
    frlq::batch::BatchSpec spec = frlq::batch::ParseBatchSpec(frlq::fuzz::AsText(data, size), label);
    (void)frlq::batch::PlanBatch(std::move(spec));
  });
  return 0;
}
