#include "batch/job_record.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "core/provenance.h"
#include "core/result_directory.h"

namespace frlq::batch {
namespace fs = std::filesystem;
using nlohmann::json;

std::string JobStatusName(JobStatus status) {
  switch (status) {
    case JobStatus::kOk:
      return "ok";
    case JobStatus::kSpecNotMet:
      return "spec_not_met";
    case JobStatus::kFailed:
      return "failed";
  }
  return "failed";
}

std::optional<JobStatus> ParseJobStatus(const std::string& text) {
  if (text == "ok") return JobStatus::kOk;
  if (text == "spec_not_met") return JobStatus::kSpecNotMet;
  if (text == "failed") return JobStatus::kFailed;
  return std::nullopt;
}

json JobRecord::ToJson() const {
  return json{{"id", id},
              {"index", index},
              {"kind", kind},
              {"base_config", base_config},
              {"overrides", overrides},
              {"config_hash", config_hash},
              {"status", JobStatusName(status)},
              {"exit_code", exit_code},
              {"signal", signal},
              {"message", message},
              {"wall_time_s", wall_time_s},
              {"finished_utc", finished_utc},
              {"host", host},
              {"summary_values", summary_values}};
}

JobRecord JobRecord::FromJson(const json& j) {
  try {
    JobRecord r;
    r.id = j.at("id").get<std::string>();
    r.index = j.at("index").get<int>();
    r.kind = j.at("kind").get<std::string>();
    r.base_config = j.at("base_config").get<std::string>();
    r.overrides = j.at("overrides");
    r.config_hash = j.at("config_hash").get<std::string>();
    const auto status = ParseJobStatus(j.at("status").get<std::string>());
    if (!status) throw std::runtime_error("unknown status " + j.at("status").dump());
    r.status = *status;
    r.exit_code = j.at("exit_code").get<int>();
    r.signal = j.at("signal").get<int>();
    r.message = j.at("message").get<std::string>();
    r.wall_time_s = j.at("wall_time_s").get<double>();
    r.finished_utc = j.at("finished_utc").get<std::string>();
    r.host = j.at("host").get<std::string>();
    r.summary_values = j.value("summary_values", std::vector<std::string>{});
    return r;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("job record: ") + e.what());
  }
}

JobRecord MakeJobRecord(const BatchPlan& plan, const PlannedJob& job, const JobOutcome& outcome,
                        bool result_exists) {
  JobRecord r;
  r.id = job.id;
  r.index = job.index;
  r.kind = JobKindName(plan.spec.kind);
  r.base_config = job.base_config;
  for (const auto& o : job.overrides) r.overrides[o.path] = YamlToJson(o.value);
  r.config_hash = job.config_hash;
  r.exit_code = outcome.exit_code;
  r.signal = outcome.signal;
  r.wall_time_s = outcome.wall_time_s;
  r.finished_utc = UtcNowIso8601();
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0) r.host = host;
  r.message = outcome.stderr_tail;
  if (!outcome.launched) {
    r.status = JobStatus::kFailed;
  } else if (outcome.signal != 0) {
    r.status = JobStatus::kFailed;
    r.message = "killed by signal " + std::to_string(outcome.signal) + "\n" + r.message;
  } else if (outcome.exit_code == 0 && result_exists) {
    r.status = JobStatus::kOk;
  } else if (outcome.exit_code == 0) {
    r.status = JobStatus::kFailed;
    r.message = "exited 0 but wrote no result directory " + plan.ResultDirectoryOf(job).string() +
                "\n" + r.message;
  } else if (outcome.exit_code == 1) {
    r.status = JobStatus::kSpecNotMet;
  } else {
    r.status = JobStatus::kFailed;
  }
  return r;
}

std::vector<std::string> ExtractSummaryValues(const json& result,
                                              const std::vector<SummaryColumn>& columns) {
  std::vector<std::string> values;
  for (const auto& column : columns) {
    std::string text;
    try {
      const json& value = result.at(json::json_pointer(column.json_pointer));
      if (value.is_string()) {
        text = value.get<std::string>();
      } else if (!value.is_null()) {
        text = value.dump();
      }
    } catch (const json::exception&) {
      text.clear();  // pointer does not resolve: missing value
    }
    values.push_back(text);
  }
  return values;
}

std::vector<std::string> ExtractSummaryValues(const fs::path& result_json,
                                              const std::vector<SummaryColumn>& columns) {
  std::ifstream in(result_json);
  json result;
  if (in) {
    try {
      in >> result;
    } catch (const json::exception&) {
      result = json();
    }
  }
  return ExtractSummaryValues(result, columns);
}

json YamlToJson(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return nullptr;
  if (node.IsSequence()) {
    json out = json::array();
    for (const auto& element : node) out.push_back(YamlToJson(element));
    return out;
  }
  if (node.IsMap()) {
    json out = json::object();
    for (const auto& entry : node) out[entry.first.Scalar()] = YamlToJson(entry.second);
    return out;
  }
  const std::string& text = node.Scalar();
  if (node.Tag() == "!") return text;  // quoted in the YAML: a string
  if (text == "true" || text == "True") return true;
  if (text == "false" || text == "False") return false;
  if (text == "~" || text == "null") return nullptr;
  if (!text.empty()) {
    char* end = nullptr;
    const long long integer = std::strtoll(text.c_str(), &end, 10);
    if (end && *end == '\0') return integer;
    const double number = std::strtod(text.c_str(), &end);
    if (end && *end == '\0') return number;
  }
  return text;
}

void WriteJobRecord(const fs::path& path, const JobRecord& record) {
  WriteFileAtomically(path, record.ToJson().dump(2) + "\n");
}

std::optional<JobRecord> ReadJobRecord(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    json j;
    in >> j;
    return JobRecord::FromJson(j);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace frlq::batch
