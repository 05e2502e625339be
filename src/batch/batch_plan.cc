#include "batch/batch_plan.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>

#include "batch/yaml_override.h"
#include "core/input_error.h"
#include "core/input_file.h"
#include "core/yaml_view.h"

namespace frlq::batch {
namespace fs = std::filesystem;
namespace {

// Longest id slug (after "NNNN-"); longer slugs are cut and suffixed with a hash of the full one
// so that ids stay unique and readable in a directory listing.
constexpr std::size_t kMaxSlugLength = 60;

std::string SlugText(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '[' || c == ']' || c == '{' || c == '}' || c == ' ' || c == '"' || c == '\'') {
      continue;
    }
    const bool keep =
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '+';
    out += keep ? c : '_';
  }
  return out.empty() ? "_" : out;
}

std::string LastComponent(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string MakeId(int index, const std::string& slug) {
  char number[16];
  std::snprintf(number, sizeof number, "%04d", index);
  std::string cut = slug;
  if (cut.size() > kMaxSlugLength) {
    cut = cut.substr(0, kMaxSlugLength - 9) + "-" + StableHash(slug).substr(0, 8);
  }
  return cut.empty() ? std::string(number) : std::string(number) + "-" + cut;
}

// The generated config by the definition: WithOverride for each override and the forced output
// key, then one emit. Copies the whole config once per override (Clone).
std::string ConfigTextByCopies(const BatchPlan& plan, const PlannedJob& job, const YAML::Node& base,
                               const std::vector<std::string>& override_keys,
                               const YAML::Node& forced_value) {
  // yaml-cpp nodes are handles with reference semantics: assigning to a handle that refers to
  // the cached base config would overwrite the cache, so rebind with reset() instead.
  YAML::Node config;
  config.reset(base);
  for (std::size_t i = 0; i < job.overrides.size(); ++i) {
    const OverrideSource source{plan.spec.file, override_keys[i], job.base_config};
    config.reset(WithOverride(config, job.overrides[i].path, job.overrides[i].value, source));
  }
  const OverrideSource forced{plan.spec.file, "output_key", job.base_config};
  config.reset(WithOverride(config, plan.spec.output_key, forced_value, forced));
  YAML::Emitter out;
  out << config;
  return std::string(out.c_str()) + "\n";
}

// Whether a node's tree has a node twice (a YAML alias): emitting it would write anchors, which
// the fast path does not reproduce. Pairwise identity test, once per base config and per value.
bool HasSharedNodes(const YAML::Node& root) {
  std::vector<YAML::Node> seen;
  bool shared = false;
  auto visit = [&](auto&& self, const YAML::Node& node) -> void {
    if (shared) return;
    for (const auto& other : seen) {
      if (other.is(node)) {
        shared = true;
        return;
      }
    }
    seen.push_back(node);
    if (node.IsSequence()) {
      for (const auto& element : node) self(self, element);
    } else if (node.IsMap()) {
      for (const auto& entry : node) {
        self(self, entry.first);
        self(self, entry.second);
      }
    }
  };
  visit(visit, root);
  return shared;
}

// The overrides of one job as a tree of path components; a leaf holds its value.
// Each child carries its own key: a std::pair<std::string, OverrideTree> member would need the
// complete type (libstdc++'s pair asserts it under clang), a vector of the struct itself does not.
struct OverrideTree {
  std::string key;                     // path component of this node in its parent
  std::vector<OverrideTree> children;  // in the order first set
  const YAML::Node* value = nullptr;
};

// Thrown inside FastConfigText when the overrides do something the fast path does not
// reproduce; the job's config is then made by ConfigTextByCopies, which also gives the error
// message for a path that is invalid.
struct NotOnTheFastPath {};

// The emitter calls yaml-cpp's `out << node` makes for each node event (its EmitFromEvents, which
// libyaml-cpp does not export; the same state machine here), so that the fast path writes the
// same text byte for byte (batch_plan_test compares them on random documents).
class NodeEventEmitter {
 public:
  explicit NodeEventEmitter(YAML::Emitter& out) : out_(out) {}
  void OnNull() {
    BeginNode();
    out_ << YAML::Null;
  }
  void OnScalar(const std::string& tag, const std::string& value) {
    BeginNode();
    EmitTag(tag);
    out_ << value;
  }
  void OnSequenceStart(const std::string& tag, YAML::EmitterStyle::value style) {
    BeginNode();
    EmitTag(tag);
    EmitStyle(style);
    out_.RestoreGlobalModifiedSettings();
    out_ << YAML::BeginSeq;
    states_.push_back(State::kSequenceEntry);
  }
  void OnSequenceEnd() {
    out_ << YAML::EndSeq;
    states_.pop_back();
  }
  void OnMapStart(const std::string& tag, YAML::EmitterStyle::value style) {
    BeginNode();
    EmitTag(tag);
    EmitStyle(style);
    out_.RestoreGlobalModifiedSettings();
    out_ << YAML::BeginMap;
    states_.push_back(State::kKey);
  }
  void OnMapEnd() {
    out_ << YAML::EndMap;
    states_.pop_back();
  }

 private:
  enum class State { kSequenceEntry, kKey, kValue };
  void BeginNode() {
    if (states_.empty()) return;
    if (states_.back() == State::kKey) {
      out_ << YAML::Key;
      states_.back() = State::kValue;
    } else if (states_.back() == State::kValue) {
      out_ << YAML::Value;
      states_.back() = State::kKey;
    }
  }
  void EmitTag(const std::string& tag) {
    if (!tag.empty() && tag != "?" && tag != "!") out_ << YAML::VerbatimTag(tag);
  }
  void EmitStyle(YAML::EmitterStyle::value style) {
    if (style == YAML::EmitterStyle::Block) out_ << YAML::Block;
    if (style == YAML::EmitterStyle::Flow) out_ << YAML::Flow;
  }
  YAML::Emitter& out_;
  std::vector<State> states_;
};

// Emits `node` as `out << node` does for a tree without aliases (the events of yaml-cpp's
// NodeEvents).
void EmitNode(NodeEventEmitter& events, const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
      return;
    case YAML::NodeType::Null:
      events.OnNull();
      return;
    case YAML::NodeType::Scalar:
      events.OnScalar(node.Tag(), node.Scalar());
      return;
    case YAML::NodeType::Sequence:
      events.OnSequenceStart(node.Tag(), node.Style());
      for (const auto& element : node) EmitNode(events, element);
      events.OnSequenceEnd();
      return;
    case YAML::NodeType::Map:
      events.OnMapStart(node.Tag(), node.Style());
      for (const auto& entry : node) {
        EmitNode(events, entry.first);
        EmitNode(events, entry.second);
      }
      events.OnMapEnd();
      return;
  }
}

// Emits `node` with the overrides of `tree` applied, as WithOverride would have left it.
void EmitOverridden(NodeEventEmitter& events, const YAML::Node& node, const OverrideTree& tree) {
  if (tree.value) {
    EmitNode(events, *tree.value);
    return;
  }
  if (!node.IsDefined() || node.IsNull()) {
    // WithOverride makes a new map (default style, no tag) holding the new keys.
    events.OnMapStart("", YAML::EmitterStyle::Default);
    for (const OverrideTree& child : tree.children) {
      events.OnScalar("", child.key);
      EmitOverridden(events, YAML::Node(), child);
    }
    events.OnMapEnd();
    return;
  }
  if (node.IsMap()) {
    std::vector<bool> used(tree.children.size(), false);
    events.OnMapStart(node.Tag(), node.Style());
    for (const auto& entry : node) {
      EmitNode(events, entry.first);
      std::size_t match = tree.children.size();
      if (entry.first.IsScalar()) {
        // The first entry with the key is the one `node[key]` finds.
        for (std::size_t c = 0; c < tree.children.size(); ++c) {
          if (!used[c] && tree.children[c].key == entry.first.Scalar()) match = c;
        }
      }
      if (match < tree.children.size()) {
        used[match] = true;
        EmitOverridden(events, entry.second, tree.children[match]);
      } else {
        EmitNode(events, entry.second);
      }
    }
    // Missing keys are appended in the order they were first set.
    for (std::size_t c = 0; c < tree.children.size(); ++c) {
      if (used[c]) continue;
      events.OnScalar("", tree.children[c].key);
      EmitOverridden(events, YAML::Node(), tree.children[c]);
    }
    events.OnMapEnd();
    return;
  }
  if (node.IsSequence()) {
    std::vector<const OverrideTree*> at(node.size(), nullptr);
    for (const OverrideTree& child : tree.children) {
      const std::string& key = child.key;
      bool numeric = !key.empty() && key.size() < 10;
      for (char c : key) numeric = numeric && c >= '0' && c <= '9';
      if (!numeric) throw NotOnTheFastPath{};
      const std::size_t index = std::stoul(key);
      if (index >= node.size() || at[index]) throw NotOnTheFastPath{};
      at[index] = &child;
    }
    events.OnSequenceStart(node.Tag(), node.Style());
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (at[i]) {
        EmitOverridden(events, node[i], *at[i]);
      } else {
        EmitNode(events, node[i]);
      }
    }
    events.OnSequenceEnd();
    return;
  }
  throw NotOnTheFastPath{};  // a path through a scalar: an error, worded by WithOverride
}

// The generated config without copying the base config: the overrides are applied while it is
// emitted. nullopt when the overrides overlap (one path a prefix of another or set twice), a
// value has aliases or a path is invalid: ConfigTextByCopies then makes it (the definition;
// batch_plan_test checks that both give the same text).
std::optional<std::string> FastConfigText(const YAML::Node& base,
                                          const std::vector<Override>& overrides,
                                          const std::string& output_key,
                                          const YAML::Node& forced_value) {
  OverrideTree tree;
  auto add = [&](const std::string& path, const YAML::Node& value) {
    if (path.empty() || HasSharedNodes(value)) return false;
    OverrideTree* at = &tree;
    std::size_t begin = 0;
    for (;;) {
      const std::size_t dot = path.find('.', begin);
      const std::string part = path.substr(begin, dot == std::string::npos ? dot : dot - begin);
      if (part.empty() || at->value) return false;
      auto found = std::find_if(at->children.begin(), at->children.end(),
                                [&](const OverrideTree& child) { return child.key == part; });
      if (found == at->children.end()) {
        at->children.emplace_back();
        at->children.back().key = part;
        found = std::prev(at->children.end());
      }
      at = &*found;
      if (dot == std::string::npos) break;
      begin = dot + 1;
    }
    if (at->value || !at->children.empty()) return false;
    at->value = &value;
    return true;
  };
  for (const auto& o : overrides) {
    if (!add(o.path, o.value)) return std::nullopt;
  }
  if (!add(output_key, forced_value)) return std::nullopt;
  try {
    YAML::Emitter out;
    NodeEventEmitter events(out);
    EmitOverridden(events, base, tree);
    if (!out.good()) return std::nullopt;
    return std::string(out.c_str()) + "\n";
  } catch (const NotOnTheFastPath&) {
    return std::nullopt;
  }
}

// Reads each base config once, checking it exists and is a mapping (the error names the batch
// key that chose it).
const BaseConfig& LoadBaseConfig(BatchPlan& plan, const std::string& path,
                                 const std::string& batch_key) {
  auto found = plan.base_configs.find(path);
  if (found != plan.base_configs.end()) return found->second;
  // The error_code overload: the throwing one raises filesystem_error (exit 3, "internal
  // error") for a name the OS refuses, e.g. over 255 bytes (found by the batch_file fuzzer).
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    throw InputError(plan.spec.file, batch_key, path,
                     "an existing config file (relative paths are relative to the working "
                     "directory " +
                         fs::current_path().string() + ")" +
                         (error ? "; the system says: " + error.message() : std::string()));
  }
  const std::string text = ReadInputFile(path, InputFileKind::kConfig);
  const YamlView view = YamlView::LoadString(text, path);
  if (!view.IsMap()) view.Fail("a config mapping with a top-level output_directory");
  BaseConfig base;
  base.root = view.node();
  base.text_hash = StableHash(text);
  base.has_aliases = HasSharedNodes(base.root);
  return plan.base_configs.emplace(path, std::move(base)).first->second;
}

// Length-prefixed, so that no two different field lists give the same key text.
void AppendKeyField(std::string& key, const std::string& field) {
  key += std::to_string(field.size());
  key += ':';
  key += field;
}

// Everything of a node the emitted text depends on: type, tag, style, scalar text, children
// in order.
void AppendNodeKey(std::string& key, const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
      key += 'U';
      return;
    case YAML::NodeType::Null:
      key += 'N';
      AppendKeyField(key, node.Tag());
      return;
    case YAML::NodeType::Scalar:
      key += 'S';
      AppendKeyField(key, node.Tag());
      AppendKeyField(key, node.Scalar());
      return;
    case YAML::NodeType::Sequence:
      key += 'Q';
      AppendKeyField(key, node.Tag());
      key += std::to_string(static_cast<int>(node.Style()));
      key += '[';
      for (const auto& element : node) AppendNodeKey(key, element);
      key += ']';
      return;
    case YAML::NodeType::Map:
      key += 'M';
      AppendKeyField(key, node.Tag());
      key += std::to_string(static_cast<int>(node.Style()));
      key += '{';
      for (const auto& entry : node) {
        AppendNodeKey(key, entry.first);
        AppendNodeKey(key, entry.second);
      }
      key += '}';
      return;
  }
}

// PlannedJob::config_key. The version number changes whenever the way configs are generated
// does (then every key differs and a resume compares config hashes, which stay exact).
std::string ConfigKey(const BatchPlan& plan, const PlannedJob& job, const BaseConfig& base) {
  std::string key = "frlq batch config key 1\n";
  AppendKeyField(key, base.text_hash);
  AppendKeyField(key, plan.spec.output_key);
  AppendKeyField(key, plan.ResultDirectoryOf(job).string());
  for (const Override& o : job.overrides) {
    AppendKeyField(key, o.path);
    AppendNodeKey(key, o.value);
    // A value with anchors is emitted with them: its text tells copies from aliases.
    if (!o.value.IsScalar() && HasSharedNodes(o.value)) AppendKeyField(key, FlowText(o.value));
  }
  return StableHash(key);
}

// The batch-file key of each override of `job`, for error messages: "jobs[2].overrides.PATH"
// or "sweep.PATH[k]" (the sweep position recovered from the job index, last axis fastest).
std::vector<std::string> OverrideKeys(const BatchPlan& plan, const PlannedJob& job) {
  const BatchSpec& s = plan.spec;
  std::vector<std::string> keys;
  const auto index = static_cast<std::size_t>(job.index);
  if (index < s.jobs.size()) {
    for (const auto& o : job.overrides) {
      keys.push_back("jobs[" + std::to_string(index) + "].overrides." + o.path);
    }
    return keys;
  }
  if (s.sweep.empty()) return keys;
  std::size_t rest = index - s.jobs.size();
  std::vector<std::size_t> position(s.sweep.size(), 0);
  for (std::size_t a = s.sweep.size(); a-- > 0;) {
    position[a] = rest % s.sweep[a].values.size();
    rest /= s.sweep[a].values.size();
  }
  for (std::size_t a = 0; a < s.sweep.size(); ++a) {
    if (s.sweep[a].path == kBaseConfigKey) continue;
    keys.push_back("sweep." + s.sweep[a].path + "[" + std::to_string(position[a]) + "]");
  }
  return keys;
}

std::string MakeConfigText(const BatchPlan& plan, const PlannedJob& job) {
  const auto found = plan.base_configs.find(job.base_config);
  Require(found != plan.base_configs.end(),
          "MakeConfigText: base config " + job.base_config + " not in the plan");
  const BaseConfig& base = found->second;
  const YAML::Node forced_value(plan.ResultDirectoryOf(job).string());
  std::optional<std::string> text;
  if (!base.has_aliases) {
    text = FastConfigText(base.root, job.overrides, plan.spec.output_key, forced_value);
  }
  if (!text) {
    text = ConfigTextByCopies(plan, job, base.root, OverrideKeys(plan, job), forced_value);
  }
  return std::move(*text);
}

void Finish(BatchPlan& plan, PlannedJob& job, const std::string& base_key) {
  const BaseConfig& base = LoadBaseConfig(plan, job.base_config, base_key);
  job.config_key = ConfigKey(plan, job, base);
  job.parameter_values.assign(plan.parameter_columns.size(), "");
  for (std::size_t c = 0; c < plan.parameter_columns.size(); ++c) {
    const std::string& column = plan.parameter_columns[c];
    if (column == kBaseConfigKey) {
      job.parameter_values[c] = job.base_config;
      continue;
    }
    for (const auto& o : job.overrides) {
      if (o.path == column) job.parameter_values[c] = FlowText(o.value);
    }
  }
}

}  // namespace

fs::path BatchPlan::JobDirectory(const PlannedJob& job) const {
  return OutputDirectory() / "jobs" / job.id;
}
fs::path BatchPlan::ResultDirectoryOf(const PlannedJob& job) const {
  return JobDirectory(job) / "result";
}
fs::path BatchPlan::ConfigPath(const PlannedJob& job) const {
  return JobDirectory(job) / "config.yaml";
}
fs::path BatchPlan::ResultJsonPath(const PlannedJob& job) const {
  return ResultDirectoryOf(job) / spec.result_file;
}
fs::path BatchPlan::RecordPath(const PlannedJob& job) const {
  return JobDirectory(job) / "job.json";
}

std::string StableHash(const std::string& text) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;  // FNV-1a 64 prime
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

BatchPlan PlanBatch(BatchSpec spec) {
  BatchPlan plan;
  plan.spec = std::move(spec);
  const BatchSpec& s = plan.spec;

  plan.parameter_columns.push_back(kBaseConfigKey);
  auto add_column = [&](const std::string& path) {
    if (std::find(plan.parameter_columns.begin(), plan.parameter_columns.end(), path) ==
        plan.parameter_columns.end()) {
      plan.parameter_columns.push_back(path);
    }
  };
  for (const auto& axis : s.sweep) add_column(axis.path);
  for (const auto& job : s.jobs) {
    for (const auto& o : job.overrides) add_column(o.path);
  }

  int index = 0;
  for (std::size_t e = 0; e < s.jobs.size(); ++e) {
    const ExplicitJob& explicit_job = s.jobs[e];
    PlannedJob job;
    job.index = index;
    job.name = explicit_job.name;
    job.id = MakeId(index, SlugText(explicit_job.name));
    job.base_config = explicit_job.base_config.empty() ? s.base_config : explicit_job.base_config;
    job.overrides = explicit_job.overrides;
    Finish(plan, job,
           explicit_job.base_config.empty() ? "base_config"
                                            : "jobs[" + std::to_string(e) + "].base_config");
    plan.jobs.push_back(std::move(job));
    ++index;
  }

  if (!s.sweep.empty()) {
    // The plan holds every job's config text in memory, so a sweep whose product is absurd (a
    // typo such as 40 two-value axes, 2^40 jobs, which also overflows the product) is refused
    // before anything is expanded.
    constexpr std::size_t kMaxJobs = 1000000;
    const std::size_t room = s.jobs.size() < kMaxJobs ? kMaxJobs - s.jobs.size() : 0;
    std::size_t total = 1;
    for (const auto& axis : s.sweep) {
      if (!axis.values.empty() && total > room / axis.values.size()) {
        throw InputError(s.file, "sweep", std::to_string(s.sweep.size()) + " axes",
                         "a batch of at most " + std::to_string(kMaxJobs) +
                             " jobs (explicit jobs plus the product of the sweep axis lengths)");
      }
      total *= axis.values.size();
    }
    std::vector<std::size_t> position(s.sweep.size(), 0);
    for (std::size_t n = 0; n < total; ++n) {
      PlannedJob job;
      job.index = index;
      job.base_config = s.base_config;
      std::string slug;
      std::string base_key = "base_config";
      for (std::size_t a = 0; a < s.sweep.size(); ++a) {
        const SweepAxis& axis = s.sweep[a];
        const YAML::Node& value = axis.values[position[a]];
        std::string label;
        if (axis.path == kBaseConfigKey) {
          job.base_config = value.Scalar();
          base_key = "sweep." + axis.path + "[" + std::to_string(position[a]) + "]";
          label = fs::path(job.base_config).stem().string();
        } else {
          job.overrides.push_back({axis.path, value});
          label = LastComponent(axis.path) + "_" + SlugText(FlowText(value));
        }
        // Axes with a single value do not distinguish jobs; leave them out of the id.
        if (axis.values.size() > 1) slug += (slug.empty() ? "" : "-") + label;
      }
      job.id = MakeId(index, slug);
      Finish(plan, job, base_key);
      plan.jobs.push_back(std::move(job));
      ++index;
      // Odometer increment: the last axis varies fastest.
      for (std::size_t a = s.sweep.size(); a-- > 0;) {
        if (++position[a] < s.sweep[a].values.size()) break;
        position[a] = 0;
      }
    }
  }

  if (s.jobs.empty() && s.sweep.empty()) {
    PlannedJob job;
    job.index = 0;
    job.base_config = s.base_config;
    job.id = MakeId(0, SlugText(fs::path(s.base_config).stem().string()));
    Finish(plan, job, "base_config");
    plan.jobs.push_back(std::move(job));
  }
  return plan;
}

void GenerateConfigs(BatchPlan& plan, const std::vector<int>& indices) {
  for (int index : indices) {
    Require(index >= 0 && static_cast<std::size_t>(index) < plan.jobs.size(),
            "GenerateConfigs: job index " + std::to_string(index) + " outside the plan");
    PlannedJob& job = plan.jobs[static_cast<std::size_t>(index)];
    if (!job.config_text.empty()) continue;
    job.config_text = MakeConfigText(plan, job);
    job.config_hash = StableHash(job.config_text);
  }
}

std::string ConfigTextOf(const BatchPlan& plan, const PlannedJob& job) {
  if (!job.config_text.empty()) return job.config_text;
  // yaml-cpp documents no thread safety, not even for reading one document from several
  // threads: one generation at a time (the common case, GenerateConfigs before the jobs start,
  // never gets here).
  static std::mutex generation;
  std::lock_guard<std::mutex> lock(generation);
  return MakeConfigText(plan, job);
}

}  // namespace frlq::batch
