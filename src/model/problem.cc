#include "model/problem.h"

#include <filesystem>

#include "model/parameter_overrides.h"

namespace frlq {

Problem LoadProblem(const std::string& directory) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(directory)) {
    throw InputError(directory, "", directory,
                     "a problem directory containing model.yaml, design_model.yaml, spec.yaml");
  }
  for (const char* name : {"model.yaml", "design_model.yaml", "spec.yaml"}) {
    const fs::path file = fs::path(directory) / name;
    if (!fs::is_regular_file(file)) {
      throw InputError(file.string(), "", "",
                       std::string("the problem file ") + name + " in " + directory +
                           " (missing; a problem directory needs model.yaml, design_model.yaml "
                           "and spec.yaml)");
    }
  }
  const fs::path root(directory);
  DesignModels designs = LoadDesignModels((root / "design_model.yaml").string());
  Problem problem{MechanicalNetwork::LoadFile((root / "model.yaml").string()),
                  std::move(designs.models),
                  std::move(designs.descriptions),
                  designs.default_model,
                  LoadSpec((root / "spec.yaml").string()),
                  directory};
  return problem;
}

Problem LoadProblem(const std::string& directory, const std::string& overrides_path) {
  Problem problem = LoadProblem(directory);
  if (!overrides_path.empty()) ApplyParameterOverridesInPlace(problem.truth, overrides_path);
  return problem;
}

}  // namespace frlq
