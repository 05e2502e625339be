#include "core/yaml_view.h"

#include <cmath>
#include <map>
#include <vector>

#include "core/input_file.h"

namespace frlq {

YamlView::YamlView(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

namespace {

int LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : -1;
}

// Nodes visited by CheckMappingKeys at most: a 1 MiB file holds far fewer; more means anchors
// and aliases that expand exponentially ("billion laughs").
constexpr std::size_t kMaxVisitedNodes = 2'000'000;

// yaml-cpp accepts duplicate keys silently (the first wins) and keys that are sequences or
// mappings (which no config has; as<std::string>() on them throws a non-input exception). Both
// are refused here, once per document, naming the line of the offending key. Iterative walk:
// a deeply nested document must not overflow the stack.
void CheckMappingKeys(const YAML::Node& root, const std::string& file) {
  std::vector<YAML::Node> pending{root};
  std::size_t visited = 0;
  while (!pending.empty()) {
    const YAML::Node node = pending.back();
    pending.pop_back();
    if (++visited > kMaxVisitedNodes) {
      throw InputError(file, "", "",
                       "a document of at most " + std::to_string(kMaxVisitedNodes) +
                           " nodes (anchors and aliases expand it further)");
    }
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) pending.push_back(node[i]);
    } else if (node.IsMap()) {
      std::map<std::string, int> first_line;
      for (auto it = node.begin(); it != node.end(); ++it) {
        // A copy, not a reference: yaml-cpp's iterator returns a temporary proxy whose `first`
        // dies with the full expression (a reference here was a stack-use-after-scope, found by
        // the model fuzzer, tests/data/fuzz_regressions/model/).
        const YAML::Node key = it->first;
        if (!key.IsScalar()) {
          throw InputError(file, "key", key.IsSequence() ? "<sequence>"
                                        : key.IsMap()    ? "<mapping>"
                                                         : "<null>",
                           "a key that is a plain name (a sequence, mapping or empty value "
                           "cannot be a key)",
                           LineOf(key));
        }
        const auto [where, inserted] = first_line.emplace(key.Scalar(), LineOf(key));
        if (!inserted) {
          throw InputError(file, key.Scalar(), "",
                           "each key once per mapping (duplicate key; first given on line " +
                               std::to_string(where->second) + ")",
                           LineOf(key));
        }
        pending.push_back(it->second);
      }
    }
  }
}

}  // namespace

YamlView YamlView::LoadFile(const std::string& path) {
  return LoadString(ReadInputFile(path, InputFileKind::kConfig), path);
}

YamlView YamlView::LoadString(const std::string& text, const std::string& file_label) {
  if (text.size() > kMaxConfigFileBytes) {
    throw InputError(file_label, "", "",
                     "a YAML file of at most " + std::to_string(kMaxConfigFileBytes >> 20) +
                         " MiB (it has " + std::to_string(text.size()) + " bytes)");
  }
  YAML::Node root;
  try {
    root = YAML::Load(std::string(WithoutByteOrderMark(text)));
  } catch (const YAML::Exception& e) {
    throw InputError(file_label, "", e.msg, "valid YAML", e.mark.line >= 0 ? e.mark.line + 1 : -1);
  }
  CheckMappingKeys(root, file_label);
  return YamlView(root, std::make_shared<const std::string>(file_label), "");
}

int YamlView::line() const {
  const YAML::Mark mark = node_.Mark();
  return mark.line >= 0 ? mark.line + 1 : -1;
}

namespace {
thread_local YamlKeyRecorder* g_key_recorder = nullptr;
}  // namespace

YamlKeyRecorder::YamlKeyRecorder() : previous_(g_key_recorder) { g_key_recorder = this; }
YamlKeyRecorder::~YamlKeyRecorder() { g_key_recorder = previous_; }
YamlKeyRecorder* YamlKeyRecorder::Active() { return g_key_recorder; }

std::set<std::string> YamlKeyRecorder::KeysOf(const std::string& file) const {
  const auto it = keys_.find(file);
  return it == keys_.end() ? std::set<std::string>() : it->second;
}

// "a.b[3].c" -> "a.b[].c", with the segment after a map iterated by Entries() -> "<name>".
std::string YamlKeyRecorder::Pattern(const std::string& file, const std::string& path) const {
  const auto maps = name_maps_.find(file);
  std::string pattern;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      i = path.find(']', i);
      i = i == std::string::npos ? path.size() : i + 1;
      pattern += "[]";
      continue;
    }
    if (path[i] == '.') ++i;
    std::size_t end = i;
    while (end < path.size() && path[end] != '.' && path[end] != '[') ++end;
    const bool free_name = maps != name_maps_.end() && maps->second.count(pattern) > 0;
    pattern += (pattern.empty() ? "" : ".") + (free_name ? std::string("<name>")
                                                         : path.substr(i, end - i));
    i = end;
  }
  return pattern;
}

void YamlKeyRecorder::RecordKey(const std::string& file, const std::string& parent_path,
                                std::string_view key) {
  const std::string parent = Pattern(file, parent_path);
  const auto maps = name_maps_.find(file);
  const bool free_name = maps != name_maps_.end() && maps->second.count(parent) > 0;
  keys_[file].insert((parent.empty() ? "" : parent + ".") +
                     (free_name ? std::string("<name>") : std::string(key)));
}

void YamlKeyRecorder::RecordNameMap(const std::string& file, const std::string& path) {
  const std::string pattern = Pattern(file, path);
  name_maps_[file].insert(pattern);
  keys_[file].insert((pattern.empty() ? "" : pattern + ".") + "<name>");
}

bool YamlView::Has(std::string_view key) const {
  if (g_key_recorder && node_.IsMap()) g_key_recorder->RecordKey(*file_, path_, key);
  return node_.IsMap() && node_[std::string(key)] && !node_[std::string(key)].IsNull();
}

YamlView YamlView::Required(std::string_view key) const {
  const std::string child_path = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  if (!node_.IsMap()) Fail("a mapping with key '" + std::string(key) + "'");
  if (g_key_recorder) g_key_recorder->RecordKey(*file_, path_, key);
  YAML::Node child = node_[std::string(key)];
  if (!child || child.IsNull()) {
    throw InputError(*file_, child_path, "", "a value (required key)", line());
  }
  return YamlView(child, file_, child_path);
}

std::optional<YamlView> YamlView::Optional(std::string_view key) const {
  if (!Has(key)) return std::nullopt;
  return Required(key);
}

std::vector<YamlView> YamlView::Elements() const {
  if (!node_.IsSequence()) Fail("a sequence");
  std::vector<YamlView> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.push_back(YamlView(node_[i], file_, path_ + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<std::pair<std::string, YamlView>> YamlView::Entries() const {
  if (!node_.IsMap()) Fail("a mapping");
  if (g_key_recorder) g_key_recorder->RecordNameMap(*file_, path_);
  std::vector<std::pair<std::string, YamlView>> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    out.emplace_back(key, YamlView(it->second, file_, path_.empty() ? key : path_ + "." + key));
  }
  return out;
}

void YamlView::CheckKeys(std::initializer_list<std::string_view> allowed) const {
  CheckKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlView::CheckKeys(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) Fail("a mapping");
  if (g_key_recorder) {
    for (const auto& a : allowed) g_key_recorder->RecordKey(*file_, path_, a);
  }
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    bool known = false;
    for (const auto& a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      const YAML::Mark mark = it->first.Mark();
      throw InputError(*file_, path_.empty() ? key : path_ + "." + key, key,
                       "a known key (unknown key; allowed: " + list + ")",
                       mark.line >= 0 ? mark.line + 1 : -1);
    }
  }
}

std::string YamlView::ValueText() const {
  if (node_.IsScalar()) return node_.Scalar();
  if (node_.IsSequence()) return "<sequence>";
  if (node_.IsMap()) return "<mapping>";
  return "";
}

void YamlView::Fail(const std::string& expected) const {
  throw InputError(*file_, path_, ValueText(), expected, line());
}

std::string YamlView::AsString() const {
  if (!node_.IsScalar()) Fail("a text value");
  return node_.Scalar();
}

double YamlView::AsDouble() const {
  if (!node_.IsScalar()) Fail("a number");
  const std::string& text = node_.Scalar();
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    Fail("a number");
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (used != text.size()) Fail("a number");
  if (!std::isfinite(value)) Fail("a finite number");
  return value;
}

double YamlView::AsPositiveDouble() const {
  const double value = AsDouble();
  if (!(value > 0.0)) Fail("a positive number");
  return value;
}

double YamlView::AsNonNegativeDouble() const {
  const double value = AsDouble();
  if (!(value >= 0.0)) Fail("a non-negative number");
  return value;
}

int YamlView::AsInt() const {
  const double value = AsDouble();
  if (value != std::floor(value) || std::abs(value) > 2e9) Fail("an integer");
  return static_cast<int>(value);
}

bool YamlView::AsBool() const {
  if (!node_.IsScalar()) Fail("true or false");
  const std::string& text = node_.Scalar();
  if (text == "true" || text == "True" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "False" || text == "no" || text == "off") return false;
  Fail("true or false");
}

std::vector<double> YamlView::AsDoubleVector() const {
  std::vector<double> out;
  for (const auto& element : Elements()) out.push_back(element.AsDouble());
  return out;
}

std::string YamlView::AsChoice(std::initializer_list<std::string_view> choices) const {
  const std::string value = AsString();
  std::string list;
  for (auto c : choices) {
    if (value == c) return value;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  Fail("one of: " + list);
}

double YamlView::GetDouble(std::string_view key, double default_value) const {
  return Has(key) ? Required(key).AsDouble() : default_value;
}
double YamlView::GetPositiveDouble(std::string_view key, double default_value) const {
  return Has(key) ? Required(key).AsPositiveDouble() : default_value;
}
int YamlView::GetInt(std::string_view key, int default_value) const {
  return Has(key) ? Required(key).AsInt() : default_value;
}
bool YamlView::GetBool(std::string_view key, bool default_value) const {
  return Has(key) ? Required(key).AsBool() : default_value;
}
std::string YamlView::GetString(std::string_view key, const std::string& default_value) const {
  return Has(key) ? Required(key).AsString() : default_value;
}

}  // namespace frlq
