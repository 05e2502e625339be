// The record of one finished job (<job directory>/job.json) and the values summary.csv takes
// from the job's result.json.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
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
  JobStatus status = JobStatus::kFailed;
  int exit_code = -1;  ///< -1 when the process did not exit normally
  int signal = 0;
  std::string message;  ///< stderr tail or the reason for the status
  double wall_time_s = 0.0;
  std::string finished_utc;
  std::string host;  ///< host name of the process that ran the job
  /// Values of BatchSpec::summary_columns from result.json ("" where missing), in column order.
  std::vector<std::string> summary_values;
  /// True when this record was found from an earlier run and the job was not run again.
  bool reused = false;

  nlohmann::json ToJson() const;
  /// Throws std::runtime_error when `json` lacks a field or has a wrong type.
  static JobRecord FromJson(const nlohmann::json& json);
};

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
/// Reads a job.json; nullopt when missing or unreadable (a torn or foreign file counts as no
/// record, so the job runs again).
std::optional<JobRecord> ReadJobRecord(const std::filesystem::path& path);

}  // namespace frlq::batch
