// Fuzz target: a model description (problems/<name>/model.yaml), loaded and assembled at its
// nominal parameters as `frlq model` does. An assembled state space with a non-finite entry that
// was not refused with an InputError is a finding (issue 15, item 4).
#include "fuzz_harness.h"
#include "model/mechanical_network.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/model.yaml";
  frlq::fuzz::ExpectLoadOrInputError(label, [&] {
    const frlq::MechanicalNetwork network =
        frlq::MechanicalNetwork::LoadString(frlq::fuzz::AsText(data, size), label);
    const frlq::StateSpace ss = network.AssembleStateSpace();
    if (!ss.A.allFinite() || !ss.B.allFinite() || !ss.C.allFinite() || !ss.D.allFinite()) {
      frlq::fuzz::Finding("assembled a state space with non-finite entries without an error");
    }
  });
  return 0;
}
