#include "batch/yaml_override.h"

#include <vector>

#include "core/input_error.h"

namespace frlq::batch {
namespace {

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  parts.push_back(current);
  return parts;
}

std::string Prefix(const std::vector<std::string>& parts, std::size_t count) {
  std::string prefix;
  for (std::size_t i = 0; i < count; ++i) prefix += (i ? "." : "") + parts[i];
  return prefix.empty() ? "<root>" : prefix;
}

[[noreturn]] void Fail(const OverrideSource& source, const std::string& path,
                       const std::string& value, const std::string& expected) {
  throw InputError(source.batch_file, source.batch_key, value,
                   expected + " (override '" + path + "' on config " + source.config_file + ")");
}

// Functional update: rebuilds the spine from `node` down to the target so that neither `root`
// nor `value` is aliased by the result (yaml-cpp nodes have reference semantics).
YAML::Node Rebuild(const YAML::Node& node, const std::vector<std::string>& parts, std::size_t i,
                   const YAML::Node& value, const std::string& path, const OverrideSource& source) {
  if (i == parts.size()) return YAML::Clone(value);
  const std::string& key = parts[i];
  if (key.empty()) Fail(source, path, path, "a dotted path without empty components");
  if (!node.IsDefined() || node.IsNull()) {
    YAML::Node map(YAML::NodeType::Map);
    map[key] = Rebuild(YAML::Node(), parts, i + 1, value, path, source);
    return map;
  }
  if (node.IsMap()) {
    YAML::Node copy = YAML::Clone(node);
    const YAML::Node existing = node[key];  // const lookup: does not insert
    copy[key] = Rebuild(existing, parts, i + 1, value, path, source);
    return copy;
  }
  if (node.IsSequence()) {
    std::size_t index = 0;
    bool numeric = !key.empty() && key.size() < 10;
    for (char c : key) numeric = numeric && c >= '0' && c <= '9';
    if (numeric) index = static_cast<std::size_t>(std::stoul(key));
    if (!numeric || index >= node.size()) {
      Fail(source, path, key,
           "an index 0.." + std::to_string(node.size() == 0 ? 0 : node.size() - 1) +
               " into the sequence '" + Prefix(parts, i) + "' (of " + std::to_string(node.size()) +
               " elements)");
    }
    YAML::Node copy = YAML::Clone(node);
    copy[index] = Rebuild(node[index], parts, i + 1, value, path, source);
    return copy;
  }
  Fail(source, path, key,
       "a path through mappings, but '" + Prefix(parts, i) + "' is the scalar '" + node.Scalar() +
           "'");
}

}  // namespace

YAML::Node WithOverride(const YAML::Node& root, const std::string& dotted_path,
                        const YAML::Node& value, const OverrideSource& source) {
  if (dotted_path.empty()) Fail(source, dotted_path, "", "a non-empty dotted path");
  const YAML::Node& const_root = root;
  return Rebuild(const_root, SplitPath(dotted_path), 0, value, dotted_path, source);
}

std::string FlowText(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (!node.IsDefined() || node.IsNull()) return "null";
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

}  // namespace frlq::batch
