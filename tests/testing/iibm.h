// Shared test helper: the IIBM axis-1 problem of Lee & Rutherford (1999).
#pragma once

#include <string>

#include "model/problem.h"

namespace frlq::testing {

/// Absolute path of problems/iibm_axis1 in the source tree.
inline std::string IibmProblemDirectory() {
  return std::string(FRLQ_SOURCE_DIR) + "/problems/iibm_axis1";
}
/// Path of a file in problems/iibm_axis1 ("model.yaml", "model_free_structure.yaml", ...).
inline std::string IibmProblemFile(const std::string& name) {
  return IibmProblemDirectory() + "/" + name;
}
/// The loaded problem (truth model, design models, spec).
inline Problem LoadIibmProblem() { return LoadProblem(IibmProblemDirectory()); }

}  // namespace frlq::testing
