#pragma once
// Which named feedback signal is not an output of a plant: the one check tune and evaluate make
// on every truth model before any computation, so that a wrong signal name is the user's input
// (exit 2, naming the key) and not an internal error deep in CloseLoop.

#include <optional>
#include <string>

#include "control/closed_loop.h"
#include "linear/state_space.h"

namespace frlq {

/// A named signal that `plant` does not output.
struct UnknownFeedbackSignal {
  std::string key;          ///< "position_output", "velocity_output" or "performance_output"
  std::string name;         ///< the name given
  std::string known_names;  ///< the plant's output names, comma separated
};

/// The first non-empty signal name of `signals` (position, velocity, performance, in that order)
/// that is not one of `plant.output_names`, or nullopt when all are. Empty names mean the
/// default output index and are not checked here.
inline std::optional<UnknownFeedbackSignal> FindUnknownFeedbackSignal(
    const FeedbackSignals& signals, const StateSpace& plant) {
  const std::pair<const char*, const std::string*> named[] = {
      {"position_output", &signals.position_output},
      {"velocity_output", &signals.velocity_output},
      {"performance_output", &signals.performance_output}};
  for (const auto& [key, name] : named) {
    if (name->empty()) continue;
    std::string known;
    bool found = false;
    for (const std::string& output : plant.output_names) {
      found = found || output == *name;
      known += (known.empty() ? "" : ", ") + output;
    }
    if (!found) return UnknownFeedbackSignal{key, *name, known};
  }
  return std::nullopt;
}

}  // namespace frlq
