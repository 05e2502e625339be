#include "batch/batch_spec.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "core/input_error.h"
#include "core/input_file.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"

namespace frlq::batch {
namespace {

// Built-in summary.csv columns; summary_columns may not reuse these names.
const std::vector<std::string> kBuiltinColumns = {"id", "status", "exit_code", "wall_time_s"};

bool IsValidName(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

// A dotted path: non-empty components of [A-Za-z0-9_-] separated by single dots.
bool IsValidDottedPath(const std::string& path) {
  if (path.empty() || path.front() == '.' || path.back() == '.') return false;
  if (path.find("..") != std::string::npos) return false;
  return std::all_of(path.begin(), path.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

void CheckOverridePath(const YamlView& at, const std::string& path, const std::string& output_key) {
  if (path == kBaseConfigKey) return;
  if (!IsValidDottedPath(path)) {
    throw InputError(at.file(), at.path(), path,
                     "a dotted path of config keys such as optimizer.seed (letters, digits, _ -)",
                     at.line());
  }
  if (path == output_key || path.rfind(output_key + ".", 0) == 0) {
    throw InputError(at.file(), at.path(), path,
                     "another key: the batch sets each job's " + output_key +
                         " to <output_directory>/jobs/<job id>/result",
                     at.line());
  }
}

std::vector<Override> ParseOverrides(const YamlView& map, const std::string& output_key) {
  std::vector<Override> overrides;
  for (const auto& [key, value] : map.Entries()) {
    CheckOverridePath(value, key, output_key);
    if (key == kBaseConfigKey) value.Fail("a config key (put base_config beside overrides)");
    overrides.push_back({key, YAML::Clone(value.node())});
  }
  return overrides;
}

}  // namespace

std::string JobKindName(JobKind kind) {
  switch (kind) {
    case JobKind::kTune:
      return "tune";
    case JobKind::kEvaluate:
      return "evaluate";
    case JobKind::kIdentify:
      return "identify";
  }
  return "unknown";
}

BatchSpec ParseBatchSpec(const std::string& text, const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  if (!root.IsMap()) root.Fail("a mapping with batch_name, kind, output_directory, ...");
  root.CheckKeys({"batch_name", "kind", "base_config", "output_directory", "output_key", "jobs",
                  "sweep", "result_file", "summary_columns", "report"});
  BatchSpec spec;
  spec.file = file_label;
  spec.text = text;

  const YamlView name = root.Required("batch_name");
  spec.batch_name = name.AsString();
  if (!IsValidName(spec.batch_name)) name.Fail("a name of letters, digits, '_', '-' or '.'");

  const std::string kind = root.Required("kind").AsChoice({"tune", "evaluate", "identify"});
  spec.kind = kind == "tune"       ? JobKind::kTune
              : kind == "evaluate" ? JobKind::kEvaluate
                                   : JobKind::kIdentify;

  if (const auto base = root.Optional("base_config")) {
    spec.base_config = base->AsString();
    if (spec.base_config.empty()) base->Fail("a config file path");
  }
  const YamlView output = root.Required("output_directory");
  spec.output_directory = output.AsString();
  if (spec.output_directory.empty()) output.Fail("a directory path");
  if (const auto key = root.Optional("output_key")) {
    spec.output_key = key->AsString();
    if (!IsValidDottedPath(spec.output_key)) {
      key->Fail("a dotted path of config keys such as output_directory");
    }
  }

  if (const auto result_file = root.Optional("result_file")) {
    spec.result_file = result_file->AsString();
    if (spec.result_file.empty() || spec.result_file.front() == '/' ||
        spec.result_file.find("..") != std::string::npos) {
      result_file->Fail("a file name inside the job's result directory, such as result.json");
    }
  }

  std::set<std::string> job_names;
  if (const auto jobs = root.Optional("jobs")) {
    for (const YamlView& job_view : jobs->Elements()) {
      job_view.CheckKeys({"name", "overrides", "base_config"});
      ExplicitJob job;
      const YamlView job_name = job_view.Required("name");
      job.name = job_name.AsString();
      if (!IsValidName(job.name)) job_name.Fail("a name of letters, digits, '_', '-' or '.'");
      if (!job_names.insert(job.name).second) job_name.Fail("a job name not used before");
      if (const auto base = job_view.Optional("base_config")) job.base_config = base->AsString();
      if (const auto overrides = job_view.Optional("overrides")) {
        job.overrides = ParseOverrides(*overrides, spec.output_key);
      }
      if (job.base_config.empty() && spec.base_config.empty()) {
        job_view.Fail("a base_config (neither the job nor the batch names one)");
      }
      spec.jobs.push_back(std::move(job));
    }
  }

  bool base_config_swept = false;
  if (const auto sweep = root.Optional("sweep")) {
    for (const auto& [path, values] : sweep->Entries()) {
      CheckOverridePath(values, path, spec.output_key);
      if (!values.IsSequence() || values.node().size() == 0) {
        values.Fail("a non-empty list of values for this sweep axis");
      }
      SweepAxis axis{path, {}};
      for (const YamlView& value : values.Elements()) {
        if (path == kBaseConfigKey && (!value.node().IsScalar() || value.AsString().empty())) {
          value.Fail("a config file path");
        }
        axis.values.push_back(YAML::Clone(value.node()));
      }
      base_config_swept = base_config_swept || path == kBaseConfigKey;
      spec.sweep.push_back(std::move(axis));
    }
    if (!spec.sweep.empty() && !base_config_swept && spec.base_config.empty()) {
      throw InputError(file_label, "base_config", "",
                       "a base_config (required unless the sweep has a base_config axis)");
    }
  }
  if (spec.jobs.empty() && spec.sweep.empty() && spec.base_config.empty()) {
    throw InputError(file_label, "base_config", "", "a base_config (the batch has no jobs)");
  }

  // Names a plot may refer to.
  std::set<std::string> columns(kBuiltinColumns.begin(), kBuiltinColumns.end());
  columns.insert(kBaseConfigKey);
  for (const auto& axis : spec.sweep) columns.insert(axis.path);
  for (const auto& job : spec.jobs) {
    for (const auto& o : job.overrides) columns.insert(o.path);
  }

  if (const auto summary = root.Optional("summary_columns")) {
    for (const auto& [column, pointer_view] : summary->Entries()) {
      if (!IsValidName(column)) pointer_view.Fail("a column name of letters, digits, _ - .");
      if (columns.count(column)) {
        throw InputError(file_label, pointer_view.path(), column,
                         "a column name not already used by summary.csv (id, status, exit_code, "
                         "wall_time_s, base_config and the override paths are)",
                         pointer_view.line());
      }
      const std::string pointer = pointer_view.AsString();
      try {
        nlohmann::json::json_pointer parsed(pointer);
        (void)parsed;
      } catch (const nlohmann::json::exception&) {
        pointer_view.Fail("a JSON pointer (RFC 6901) such as /spec_met or /a/0/b");
      }
      columns.insert(column);
      spec.summary_columns.push_back({column, pointer});
    }
  }

  if (const auto report = root.Optional("report")) {
    for (const YamlView& plot_view : report->Elements()) {
      plot_view.CheckKeys({"x", "y", "group_by", "title", "x_label", "y_label"});
      ReportPlot plot;
      auto column = [&](const char* key, bool required) -> std::string {
        const auto view =
            required ? std::optional<YamlView>(plot_view.Required(key)) : plot_view.Optional(key);
        if (!view) return "";
        const std::string name_text = view->AsString();
        if (!columns.count(name_text)) {
          std::string known;
          for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c;
          view->Fail("a summary.csv column (one of: " + known + ")");
        }
        return name_text;
      };
      plot.x = column("x", true);
      plot.y = column("y", true);
      plot.group_by = column("group_by", false);
      plot.title = plot_view.GetString("title", "");
      plot.x_label = plot_view.GetString("x_label", "");
      plot.y_label = plot_view.GetString("y_label", "");
      spec.report.push_back(std::move(plot));
    }
  }
  return spec;
}

BatchSpec LoadBatchSpec(const std::string& path) {
  return ParseBatchSpec(ReadInputFile(path, InputFileKind::kConfig), path);
}

}  // namespace frlq::batch
