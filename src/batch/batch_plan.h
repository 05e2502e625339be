// The expanded batch: every job with its id, overrides and generated config text.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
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
  /// What the generated config is made of, hashed (StableHash, 16 hex digits): a key version,
  /// the bytes of the base config file, spec.output_key and the forced result directory, and
  /// each override's path and value (type, tag, style and text of every node). Equal keys give
  /// equal config texts, so a resume compares this with job.json's config_key without making
  /// the text. Computed by PlanBatch for every job.
  std::string config_key;
  /// The generated config: base config + overrides, spec.output_key (output_directory) forced
  /// to BatchPlan::ResultDirectoryOf(job). Empty until GenerateConfigs made it (PlanBatch does
  /// not: a resume needs it only for the jobs that run).
  std::string config_text;
  /// FNV-1a 64-bit hash of config_text in hex (set with config_text); a finished job whose
  /// config_key differs is still reused when the config_hash of its record equals this.
  std::string config_hash;
};

/// A base config as the plan read it, for making job configs later.
struct BaseConfig {
  YAML::Node root;          ///< the parsed file (a mapping)
  std::string text_hash;    ///< StableHash of the file's bytes (part of every config_key)
  bool has_aliases = false;  ///< the document shares nodes (anchors): configs made by copies
};

struct BatchPlan {
  BatchSpec spec;
  /// Columns describing a job in summary.csv: "base_config", then the sweep axes, then other
  /// explicit-job override paths, each once.
  std::vector<std::string> parameter_columns;
  std::vector<PlannedJob> jobs;
  /// Every base config a job names, by path as written in the batch file.
  std::map<std::string, BaseConfig> base_configs;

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

/// Expands explicit jobs and the sweep product (last axis fastest), reads every base config and
/// gives each job its id, parameter values and config_key; the config texts are made by
/// GenerateConfigs. The same spec always gives the same ids, keys and configs (resume relies on
/// it). Throws InputError when a base config is missing or not a mapping.
BatchPlan PlanBatch(BatchSpec spec);

/// Makes config_text and config_hash of the jobs at `indices` (positions in plan.jobs; others
/// are left alone). Throws InputError naming the batch file and key when an override path is
/// invalid for the job's base config (through a scalar, a missing sequence index, empty; see
/// WithOverride). `frlq batch` calls it for every job that will run before it writes anything.
void GenerateConfigs(BatchPlan& plan, const std::vector<int>& indices);

/// The config text of `job` (its config_text when already made, else made now, as
/// GenerateConfigs would). Safe to call from several threads at once. Throws as GenerateConfigs.
std::string ConfigTextOf(const BatchPlan& plan, const PlannedJob& job);

/// 64-bit FNV-1a of `text` as 16 hex digits (stable across platforms and runs).
std::string StableHash(const std::string& text);

}  // namespace frlq::batch
