// The record of one finished job (<job directory>/job.json) and the values summary.csv takes
// from the job's result.json.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "batch/batch_plan.h"
#include "batch/job_runner.h"

namespace frlq::batch {

/// ok: exit 0 with a result directory. spec_not_met: exit 1 (the run completed, its result
/// status is a failure). failed: anything else (bad input 2, internal error 3, another code, a
/// signal, not started, exit 0 without a result directory).
enum class JobStatus { kOk, kSpecNotMet, kFailed };
std::string JobStatusName(JobStatus status);
/// Inverse of JobStatusName; nullopt for unknown text.
std::optional<JobStatus> ParseJobStatus(const std::string& text);

struct JobRecord {
  std::string id;
  int index = 0;
  std::string kind;
  std::string base_config;
  nlohmann::json overrides = nlohmann::json::object();  ///< path -> value
  std::string config_hash;  ///< PlannedJob::config_hash of the config that ran
  /// PlannedJob::config_key of the config that ran; empty in records of versions before it
  /// (job.json "config_key" absent), which a resume then checks by config_hash alone.
  std::string config_key;
  JobStatus status = JobStatus::kFailed;
  int exit_code = -1;  ///< -1 when the process did not exit normally
  int signal = 0;
  std::string message;  ///< stderr tail or the reason for the status
  double wall_time_s = 0.0;
  std::string finished_utc;
  std::string host;  ///< host name of the process that ran the job
  /// Values of BatchSpec::summary_columns from result.json ("" where missing), in column order.
  std::vector<std::string> summary_values;
  /// Where summary_values came from: BatchSpec::result_file and the columns' JSON pointers, in
  /// column order. A resume reuses summary_values without reading the result file again when
  /// these equal the batch's (job.json "summary_source"; empty in records of older versions,
  /// whose values are then read again).
  std::string summary_file;
  std::vector<std::string> summary_pointers;
  /// True when this record was found from an earlier run and the job was not run again.
  bool reused = false;

  nlohmann::json ToJson() const;
  /// Throws std::runtime_error when `json` lacks a field or has a wrong type.
  static JobRecord FromJson(const nlohmann::json& json);
};

/// A record of `job` with the fields the plan determines (id, index, kind, base_config,
/// overrides, config_key, config_hash: made from ConfigTextOf when GenerateConfigs did not);
/// the outcome fields keep their defaults.
JobRecord PlannedJobRecord(const BatchPlan& plan, const PlannedJob& job);

/// The fields of a record only the process that ran the job knows (index, status, exit_code,
/// signal, message, wall_time_s, finished_utc, host, summary_values) in a compact binary form
/// (little-endian integers, length-prefixed strings): what an MPI worker sends the coordinator,
/// ~10x cheaper to decode than the record's JSON.
std::string EncodeJobOutcome(const JobRecord& record);
/// Inverse of EncodeJobOutcome: the full record, the planned fields taken from `plan`. Throws
/// std::runtime_error for a truncated or malformed message or a job index outside the plan.
JobRecord DecodeJobOutcome(std::string_view bytes, const BatchPlan& plan);

/// Maps a process outcome to a status and message (see JobStatus); `result_exists` says whether
/// the job's result directory is present after the run.
JobRecord MakeJobRecord(const BatchPlan& plan, const PlannedJob& job, const JobOutcome& outcome,
                        bool result_exists);

/// Reads the JSON file `result_json` and extracts each column's JSON pointer. A missing file,
/// invalid JSON or a pointer that does not resolve gives "" for that column. Strings are given
/// as is, numbers in nlohmann's shortest round-trip form, booleans as true/false, null as "",
/// arrays and objects as compact JSON.
std::vector<std::string> ExtractSummaryValues(const std::filesystem::path& result_json,
                                              const std::vector<SummaryColumn>& columns);
/// The same on an already parsed document.
std::vector<std::string> ExtractSummaryValues(const nlohmann::json& result,
                                              const std::vector<SummaryColumn>& columns);

/// YAML value as JSON: plain scalars that read as integer, number, bool or null become those;
/// quoted scalars stay strings; sequences and maps recursively.
nlohmann::json YamlToJson(const YAML::Node& node);

/// Writes the record to `path` atomically (WriteFileAtomically).
void WriteJobRecord(const std::filesystem::path& path, const JobRecord& record);
/// True when `record`'s summary_values were taken with `plan`'s result_file and summary_columns.
bool SummaryValuesMatch(const JobRecord& record, const BatchPlan& plan);

/// Reads a job.json; nullopt when missing or unreadable (a torn or foreign file counts as no
/// record, so the job runs again).
std::optional<JobRecord> ReadJobRecord(const std::filesystem::path& path);
/// The same for `path` relative to the open folder `directory_fd` (openat; AT_FDCWD: the working
/// directory): the resume scan opens the jobs folder once instead of resolving its whole path
/// for each of 10,000 records.
std::optional<JobRecord> ReadJobRecordAt(int directory_fd, const char* path);

}  // namespace frlq::batch
