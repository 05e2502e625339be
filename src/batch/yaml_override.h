// Dotted-path overrides on a parsed YAML document ("optimizer.seed" = 3).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace frlq::batch {

/// Where an override comes from, for error messages: the batch file and key, the base config.
struct OverrideSource {
  std::string batch_file;   ///< the batch file's path
  std::string batch_key;    ///< key path in the batch file ("sweep.optimizer.seed")
  std::string config_file;  ///< the config the override applies to
};

/// Returns a copy of `root` with the node at `dotted_path` set to a copy of `value`. Components
/// are separated by '.'; missing map keys (and null nodes) on the way are created as maps; a
/// component under a sequence must be an existing index ("stages.1.gain"). `root` is not changed.
/// Throws InputError (naming source, path, component and what was there) when the path goes
/// through a scalar, into a sequence with a non-index or out-of-range component, or is empty.
YAML::Node WithOverride(const YAML::Node& root, const std::string& dotted_path,
                        const YAML::Node& value, const OverrideSource& source);

/// Compact one-line YAML text of a node ("[-0.25]", "nlopt", "{a: 1}").
std::string FlowText(const YAML::Node& node);

}  // namespace frlq::batch
