// A positioning problem directory: the truth model, the design models and the spec.
//
//   problems/<name>/model.yaml         MechanicalNetwork (the "truth" used for evaluation)
//   problems/<name>/design_model.yaml  DesignModels (low-order models for the design)
//   problems/<name>/spec.yaml          Spec
#pragma once

#include <map>
#include <string>

#include "linear/state_space.h"
#include "model/design_model.h"
#include "model/mechanical_network.h"
#include "model/spec.h"

namespace frlq {

struct Problem {
  MechanicalNetwork truth;
  std::map<std::string, StateSpace> design_models;
  std::map<std::string, std::string> design_model_descriptions;
  std::string default_design_model;
  Spec spec;
  std::string directory;

  /// The default design model.
  const StateSpace& DefaultDesignModel() const { return design_models.at(default_design_model); }
};

/// Loads the three files of `directory`; InputError naming the missing or bad file otherwise.
Problem LoadProblem(const std::string& directory);

/// LoadProblem then ApplyParameterOverridesInPlace(truth, overrides_path) when the path is
/// non-empty.
Problem LoadProblem(const std::string& directory, const std::string& overrides_path);

}  // namespace frlq
