// Fuzz target: a parameter-override file (--parameters FILE, parameter_overrides: FILE), applied
// to the shipped problems/iibm_axis1/model.yaml and assembled, as `frlq model --parameters` does.
// An assembled state space with a non-finite entry that was not refused with an InputError is a
// finding (issue 15, item 4: "finite model entries after assembly").
#include "fuzz_harness.h"
#include "model/mechanical_network.h"
#include "model/parameter_overrides.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const frlq::MechanicalNetwork network =
      frlq::MechanicalNetwork::LoadFile(FRLQ_SOURCE_DIR "/problems/iibm_axis1/model.yaml");
  const std::string path = frlq::fuzz::WriteInputFile(data, size, "overrides.yaml");
  frlq::fuzz::ExpectLoadOrInputError(path, [&] {
    const Eigen::VectorXd p = frlq::ApplyParameterOverrides(network, path);
    const frlq::StateSpace ss = network.AssembleStateSpace(p);
    if (!ss.A.allFinite() || !ss.B.allFinite() || !ss.C.allFinite() || !ss.D.allFinite()) {
      frlq::fuzz::Finding("assembled a state space with non-finite entries without an error");
    }
  });
  return 0;
}
