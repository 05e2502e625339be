// Renamed config keys: the new name is read; the old one is still accepted for one release with
// a warning on stderr, in the wording the config vocabulary fixes (docs/config_reference.md):
//
//   warning: FILE: key 'OLD' is deprecated; use 'NEW'
//
// Giving both names is an InputError (which one was meant is unknowable).
#pragma once

#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "core/yaml_view.h"

namespace frlq {

/// Prints the deprecation warning for `old_key` of `file` (for renames that are not a plain key
/// swap, e.g. a value that changed shape). A warning, not an error: old configs keep working
/// for one release. (Header-only so that every loader can use it without a link dependency.)
inline void WarnDeprecatedKey(const std::string& file, std::string_view old_key,
                              std::string_view new_key) {
  std::cerr << "warning: " << file << ": key '" << old_key << "' is deprecated; use '" << new_key
            << "'\n";
}

/// The node under `new_key` of the map `parent`, or under `old_key` (warning printed), or
/// nullopt when neither is present. Throws InputError when both are present.
inline std::optional<YamlView> OptionalRenamed(const YamlView& parent, std::string_view new_key,
                                               std::string_view old_key) {
  const bool has_new = parent.Has(new_key);
  const bool has_old = parent.Has(old_key);
  if (has_new && has_old) {
    parent.Required(old_key).Fail("only one of '" + std::string(new_key) +
                                  "' and its deprecated name '" + std::string(old_key) + "'");
  }
  if (has_new) return parent.Required(new_key);
  if (!has_old) return std::nullopt;
  const std::string prefix = parent.path().empty() ? "" : parent.path() + ".";
  WarnDeprecatedKey(parent.file(), prefix + std::string(old_key), prefix + std::string(new_key));
  return parent.Required(old_key);
}

/// Same, the key being required: InputError naming `new_key` when neither is present.
inline YamlView RequiredRenamed(const YamlView& parent, std::string_view new_key,
                                std::string_view old_key) {
  if (auto node = OptionalRenamed(parent, new_key, old_key)) return *node;
  return parent.Required(new_key);  // throws, naming the new key
}

}  // namespace frlq
