// Low-order design models (problems/<name>/design_model.yaml).
//
//   default: rounded
//   models:
//     rounded:
//       description: "eq. (1) rounded, the paper's design model"
//       A: [[0, 1], [0, -25]]
//       B: [[0], [9]]
//       C: [[1, 0]]
//       D: [[0]]                                   # optional, zero by default
//       state_names: [slide_position_m, slide_velocity_m_s]         # optional
//       input_names: [command]                                      # optional
//       output_names: [slide_position_m]                            # optional
#pragma once

#include <map>
#include <string>

#include "linear/state_space.h"

namespace frlq {

struct DesignModels {
  std::map<std::string, StateSpace> models;
  std::map<std::string, std::string> descriptions;
  std::string default_model;  ///< a key of `models`
};

/// Loads and validates; InputError naming file/key/value on bad shapes, unknown keys, a default
/// that is not a model, or a StateSpace that fails IsValid.
DesignModels LoadDesignModels(const std::string& path);
DesignModels LoadDesignModelsString(const std::string& text, const std::string& file_label);

}  // namespace frlq
