// The expanded batch: every job with its id, overrides and generated config text.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "batch/batch_spec.h"

namespace frlq::batch {

struct PlannedJob {
  int index = 0;            ///< 0-based position in the batch (explicit jobs first, then sweep)
  std::string id;           ///< stable, readable, unique: "0007-offset_m_-0.25-seed_2"
  std::string name;         ///< explicit job's name; empty for sweep jobs
  std::string base_config;  ///< path of the config the overrides apply to
  std::vector<Override> overrides;  ///< config overrides in application order
  /// Text of each BatchPlan::parameter_columns entry for this job ("" when the job does not set
  /// it); same order and length as parameter_columns.
  std::vector<std::string> parameter_values;
  /// The generated config: base config + overrides, spec.output_key (output_directory) forced
  /// to BatchPlan::ResultDirectoryOf(job).
  std::string config_text;
  /// FNV-1a 64-bit hash of config_text in hex; a finished job is only reused when it matches.
  std::string config_hash;
};

struct BatchPlan {
  BatchSpec spec;
  /// Columns describing a job in summary.csv: "base_config", then the sweep axes, then other
  /// explicit-job override paths, each once.
  std::vector<std::string> parameter_columns;
  std::vector<PlannedJob> jobs;

  std::filesystem::path OutputDirectory() const { return spec.output_directory; }
  /// <output_directory>/jobs/<id>: holds config.yaml, job.json, stdout.txt, stderr.txt.
  std::filesystem::path JobDirectory(const PlannedJob& job) const;
  /// <job directory>/result: the subcommand's output_directory. It is a subdirectory because
  /// ResultDirectory::Commit replaces the whole output directory, which would drop the batch's
  /// own files.
  std::filesystem::path ResultDirectoryOf(const PlannedJob& job) const;
  std::filesystem::path ConfigPath(const PlannedJob& job) const;
  /// ResultDirectoryOf(job) / spec.result_file: what summary_columns read.
  std::filesystem::path ResultJsonPath(const PlannedJob& job) const;
  std::filesystem::path RecordPath(const PlannedJob& job) const;
};

/// Expands explicit jobs and the sweep product (last axis fastest) and generates every job's
/// config. The same spec always gives the same ids and configs (resume relies on it). Throws
/// InputError when a base config is missing or not a mapping or an override path is invalid
/// for it (see WithOverride).
BatchPlan PlanBatch(BatchSpec spec);

/// 64-bit FNV-1a of `text` as 16 hex digits (stable across platforms and runs).
std::string StableHash(const std::string& text);

}  // namespace frlq::batch
