#include "model/problem.h"

#include <filesystem>

#include "model/parameter_overrides.h"

namespace frlq {

Problem LoadProblem(const std::string& directory) {
  namespace fs = std::filesystem;
  // error_code overloads throughout: the throwing ones raise filesystem_error (exit 3) for a
  // name the OS refuses, e.g. a component over 255 bytes.
  std::error_code error;
  if (!fs::is_directory(directory, error)) {
    throw InputError(directory, "", directory,
                     std::string("a problem directory containing model.yaml, design_model.yaml, "
                                 "spec.yaml") +
                         (error ? "; the system says: " + error.message() : std::string()));
  }
  for (const char* name : {"model.yaml", "design_model.yaml", "spec.yaml"}) {
    const fs::path file = fs::path(directory) / name;
    if (!fs::is_regular_file(file, error)) {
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
