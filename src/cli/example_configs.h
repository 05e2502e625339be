// Commented example configs, one per command (`frlq <command> --example-config`). Each loads
// with its command's loader when run from the source tree root (it refers to the shipped
// problems/two_mass_belt); tests/docs/config_reference_test.cc loads every one.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace frlq::cli {

/// The example of `command` ("identify", "tune", "evaluate", "run", "batch"), or "" when the
/// command has none.
std::string ExampleConfig(std::string_view command);

/// The commands that have an example, in that order.
std::vector<std::string> CommandsWithExampleConfig();

}  // namespace frlq::cli
