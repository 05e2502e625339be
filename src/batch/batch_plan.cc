#include "batch/batch_plan.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "batch/yaml_override.h"
#include "core/input_error.h"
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

class BaseConfigs {
 public:
  explicit BaseConfigs(const BatchSpec& spec) : spec_(spec) {}
  const YAML::Node& Get(const std::string& path, const std::string& batch_key) {
    auto found = cache_.find(path);
    if (found != cache_.end()) return found->second;
    if (!fs::is_regular_file(path)) {
      throw InputError(spec_.file, batch_key, path,
                       "an existing config file (relative paths are relative to the working "
                       "directory " +
                           fs::current_path().string() + ")");
    }
    const YamlView view = YamlView::LoadFile(path);
    if (!view.IsMap()) view.Fail("a config mapping with a top-level output_directory");
    return cache_.emplace(path, view.node()).first->second;
  }

 private:
  const BatchSpec& spec_;
  std::map<std::string, YAML::Node> cache_;
};

void Finish(BatchPlan& plan, PlannedJob& job, BaseConfigs& configs, const std::string& base_key,
            const std::vector<std::string>& override_keys) {
  // yaml-cpp nodes are handles with reference semantics: assigning to a handle that refers to
  // the cached base config would overwrite the cache, so rebind with reset() instead.
  YAML::Node config;
  config.reset(configs.Get(job.base_config, base_key));
  for (std::size_t i = 0; i < job.overrides.size(); ++i) {
    const OverrideSource source{plan.spec.file, override_keys[i], job.base_config};
    config.reset(WithOverride(config, job.overrides[i].path, job.overrides[i].value, source));
  }
  const OverrideSource forced{plan.spec.file, "output_key", job.base_config};
  config.reset(WithOverride(config, plan.spec.output_key,
                            YAML::Node(plan.ResultDirectoryOf(job).string()), forced));
  YAML::Emitter out;
  out << config;
  job.config_text = std::string(out.c_str()) + "\n";
  job.config_hash = StableHash(job.config_text);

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

  BaseConfigs configs(s);
  int index = 0;
  for (std::size_t e = 0; e < s.jobs.size(); ++e) {
    const ExplicitJob& explicit_job = s.jobs[e];
    PlannedJob job;
    job.index = index;
    job.name = explicit_job.name;
    job.id = MakeId(index, SlugText(explicit_job.name));
    job.base_config = explicit_job.base_config.empty() ? s.base_config : explicit_job.base_config;
    job.overrides = explicit_job.overrides;
    const std::string prefix = "jobs[" + std::to_string(e) + "]";
    std::vector<std::string> keys;
    for (const auto& o : job.overrides) keys.push_back(prefix + ".overrides." + o.path);
    Finish(plan, job, configs,
           explicit_job.base_config.empty() ? "base_config" : prefix + ".base_config", keys);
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
      std::vector<std::string> keys;
      for (std::size_t a = 0; a < s.sweep.size(); ++a) {
        const SweepAxis& axis = s.sweep[a];
        const YAML::Node& value = axis.values[position[a]];
        const std::string key = "sweep." + axis.path + "[" + std::to_string(position[a]) + "]";
        std::string label;
        if (axis.path == kBaseConfigKey) {
          job.base_config = value.Scalar();
          base_key = key;
          label = fs::path(job.base_config).stem().string();
        } else {
          job.overrides.push_back({axis.path, value});
          keys.push_back(key);
          label = LastComponent(axis.path) + "_" + SlugText(FlowText(value));
        }
        // Axes with a single value do not distinguish jobs; leave them out of the id.
        if (axis.values.size() > 1) slug += (slug.empty() ? "" : "-") + label;
      }
      job.id = MakeId(index, slug);
      Finish(plan, job, configs, base_key, keys);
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
    Finish(plan, job, configs, "base_config", {});
    plan.jobs.push_back(std::move(job));
  }
  return plan;
}

}  // namespace frlq::batch
