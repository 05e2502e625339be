// Fuzz target: a batch file, parsed (ParseBatchSpec), planned (PlanBatch: base configs read, job
// ids and config keys made) and every job's config made (GenerateConfigs: overrides applied), as
// `frlq batch FILE` does before it runs any job. Relative base-config paths resolve against the working directory, the source tree (scripts/fuzz.sh and
// CTest run there), so the shipped configs/*.yaml are reachable.
#include "batch/batch_plan.h"
#include "batch/batch_spec.h"
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/batch.yaml";
  frlq::fuzz::ExpectLoadOrInputError(label, [&] {
    frlq::batch::BatchSpec spec = frlq::batch::ParseBatchSpec(frlq::fuzz::AsText(data, size), label);
    frlq::batch::BatchPlan plan = frlq::batch::PlanBatch(std::move(spec));
    // The configs are made apart from the plan (only for jobs that run); make every one.
    std::vector<int> all(plan.jobs.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    frlq::batch::GenerateConfigs(plan, all);
  });
  return 0;
}
