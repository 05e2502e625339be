// Validated access to YAML input files.
//
// A YamlView is a node of a loaded document together with its file name and key path, so that
// every accessor can throw an InputError that names file, line, key, value and expectation.
// Unknown keys are errors too (CheckKeys), because a misspelt optional key silently falling back
// to its default is the commonest configuration mistake.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/input_error.h"

namespace frlq {

/// While alive, records on the constructing thread every key that loaders accept (CheckKeys)
/// or look up (Has, Required, Optional, Get*) in the files they read, as key patterns: entries
/// of a map iterated with Entries() (names the user chooses) become "<name>", sequence elements
/// "[]" -- "parameters.<name>.value", "coordinates[].mass". docs/config_reference.md's drift
/// test loads every shipped file with a recorder and compares the patterns with the doc's
/// tables. Recorders nest (the innermost records); not for use across threads.
class YamlKeyRecorder {
 public:
  YamlKeyRecorder();
  ~YamlKeyRecorder();
  YamlKeyRecorder(const YamlKeyRecorder&) = delete;
  YamlKeyRecorder& operator=(const YamlKeyRecorder&) = delete;

  /// Key patterns recorded per file (the file label the YamlView was loaded with).
  const std::map<std::string, std::set<std::string>>& keys() const { return keys_; }
  /// The patterns of one file (empty when none was recorded).
  std::set<std::string> KeysOf(const std::string& file) const;

  /// The active recorder of this thread, or nullptr (used by YamlView).
  static YamlKeyRecorder* Active();
  void RecordKey(const std::string& file, const std::string& parent_path, std::string_view key);
  void RecordNameMap(const std::string& file, const std::string& path);

 private:
  std::string Pattern(const std::string& file, const std::string& path) const;
  std::map<std::string, std::set<std::string>> keys_;
  std::map<std::string, std::set<std::string>> name_maps_;  ///< per file, patterns of Entries()
  YamlKeyRecorder* previous_ = nullptr;
};

class YamlView {
 public:
  /// Loads `path`; throws InputError when the file is missing or not valid YAML.
  static YamlView LoadFile(const std::string& path);
  /// Parses `text` as if it came from `file_label` (for tests and embedded configs).
  static YamlView LoadString(const std::string& text, const std::string& file_label);

  const std::string& file() const { return *file_; }
  const std::string& path() const { return path_; }
  /// 1-based line of this node in its file, or -1.
  int line() const;
  const YAML::Node& node() const { return node_; }

  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool Has(std::string_view key) const;

  /// Child by key; throws InputError when missing.
  YamlView Required(std::string_view key) const;
  /// Child by key, or nullopt when missing or null.
  std::optional<YamlView> Optional(std::string_view key) const;
  /// Sequence elements (throws unless a sequence); map entries as (key, view) pairs.
  std::vector<YamlView> Elements() const;
  std::vector<std::pair<std::string, YamlView>> Entries() const;
  /// Throws InputError naming the first key not in `allowed`.
  void CheckKeys(std::initializer_list<std::string_view> allowed) const;
  void CheckKeys(const std::vector<std::string>& allowed) const;

  std::string AsString() const;
  double AsDouble() const;             ///< finite number
  double AsPositiveDouble() const;     ///< finite, > 0
  double AsNonNegativeDouble() const;  ///< finite, >= 0
  int AsInt() const;
  bool AsBool() const;
  std::vector<double> AsDoubleVector() const;
  /// AsString() that must be one of `choices`.
  std::string AsChoice(std::initializer_list<std::string_view> choices) const;

  // Convenience: child values with defaults when the key is absent.
  double GetDouble(std::string_view key, double default_value) const;
  double GetPositiveDouble(std::string_view key, double default_value) const;
  int GetInt(std::string_view key, int default_value) const;
  bool GetBool(std::string_view key, bool default_value) const;
  std::string GetString(std::string_view key, const std::string& default_value) const;

  /// Throws InputError at this node: "<file>:<line>: '<path>' = '<value>': expected <expected>".
  [[noreturn]] void Fail(const std::string& expected) const;
  /// Text of this node's scalar value (or a short rendering of a map/sequence).
  std::string ValueText() const;

 private:
  YamlView(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
};

}  // namespace frlq
