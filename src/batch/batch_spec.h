// The batch file: which frlq subcommand to run on which configs, with which overrides.
//
// A batch file is YAML (every key validated; unknown keys are errors):
//
//   batch_name: stroke_sweep            # [A-Za-z0-9_.-]+, names the report
//   kind: tune                          # tune | evaluate | identify: the frlq subcommand
//   base_config: configs/tune_axis_frlq.yaml  # required unless swept (sweep.base_config)
//   output_directory: results/batch_stroke_sweep
//   output_key: output_directory        # optional: the config key the batch sets to each job's
//                                       # result directory (default output_directory)
//   jobs:                               # optional explicit jobs
//     - {name: centre, overrides: {models.sweep.offset_m: [0.0]}, base_config: other.yaml}
//   sweep:                              # optional Cartesian product; axes in file order, the
//     models.sweep.offset_m: [[-0.25], [0.0]]   # last axis varies fastest
//     optimizer.seed: [1, 2]
//     base_config: [a.yaml, b.yaml]     # the base config itself as an axis
//   result_file: result.json            # optional: the JSON file of the job's result directory
//                                       # that summary_columns read (every command: result.json)
//   summary_columns:                    # CSV column -> JSON pointer into that file
//     settling_time_s: /evaluations/0/step/settling_time_absolute_s
//   report:                             # plots of the batch report
//     - {x: models.sweep.offset_m, y: settling_time_s, group_by: base_config,
//        title: "...", x_label: "...", y_label: "..."}
//
// Jobs are the explicit jobs (in file order) followed by the sweep product; with neither, one job
// runs the base config unchanged. Relative paths (base configs, output directory) are relative to
// the working directory, as for every frlq config.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace frlq::batch {

/// The frlq subcommand a job runs.
enum class JobKind { kTune, kEvaluate, kIdentify };
/// "tune", "evaluate", "identify".
std::string JobKindName(JobKind kind);

/// Override key that selects the base config instead of setting a config key.
inline constexpr const char* kBaseConfigKey = "base_config";

/// One dotted-path override: set `path` ("optimizer.seed") of the config to `value`.
struct Override {
  std::string path;
  YAML::Node value;
};

/// One explicit job of the `jobs:` list.
struct ExplicitJob {
  std::string name;
  std::string base_config;  ///< empty: the batch's base_config
  std::vector<Override> overrides;
};

/// One sweep axis: a dotted path (or "base_config") and the values it takes, in file order.
struct SweepAxis {
  std::string path;
  std::vector<YAML::Node> values;
};

/// One CSV column taken from each job's result.json.
struct SummaryColumn {
  std::string name;
  std::string json_pointer;  ///< RFC 6901, e.g. "/evaluations/0/step/settling_time_s"
};

/// One plot of the batch report: y against x, one series per distinct value of group_by.
/// x, y and group_by each name a sweep axis / override path, "base_config" or a summary column.
struct ReportPlot {
  std::string x;
  std::string y;
  std::string group_by;  ///< empty: a single series
  std::string title;     ///< empty: "<y> against <x>"
  std::string x_label;   ///< empty: x
  std::string y_label;   ///< empty: y
};

struct BatchSpec {
  std::string file;  ///< path of the batch file (for messages and provenance)
  std::string text;  ///< the batch file's text, verbatim
  std::string batch_name;
  JobKind kind = JobKind::kEvaluate;
  std::string base_config;  ///< may be empty when the sweep has a base_config axis
  std::string output_directory;
  /// Dotted path of the config key that names the run's output directory; the batch sets it to
  /// <output_directory>/jobs/<id>/result and no override may touch it.
  std::string output_key = "output_directory";
  /// File in each job's result directory that summary_columns read (a relative path).
  std::string result_file = "result.json";
  std::vector<ExplicitJob> jobs;
  std::vector<SweepAxis> sweep;
  std::vector<SummaryColumn> summary_columns;
  std::vector<ReportPlot> report;
};

/// Parses a batch file. Throws InputError naming file, line, key and value for any error:
/// missing or unknown keys, an empty sweep axis, an override of output_directory (the batch sets
/// it, see output_key), an invalid JSON pointer, a plot naming an unknown column, no base config
/// for some job.
BatchSpec ParseBatchSpec(const std::string& text, const std::string& file_label);
/// ReadWholeFile + ParseBatchSpec.
BatchSpec LoadBatchSpec(const std::string& path);

}  // namespace frlq::batch
