#include "batch/job_record.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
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
              {"config_key", config_key},
              {"status", JobStatusName(status)},
              {"exit_code", exit_code},
              {"signal", signal},
              {"message", message},
              {"wall_time_s", wall_time_s},
              {"finished_utc", finished_utc},
              {"host", host},
              {"summary_values", summary_values},
              {"summary_source", json{{"file", summary_file}, {"pointers", summary_pointers}}}};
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
    // Absent in job.json of versions before it was added: such a record is checked by hash.
    r.config_key = j.value("config_key", std::string());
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
    // Absent in job.json of versions before it was added: the values are then read again.
    if (const auto found = j.find("summary_source"); found != j.end() && found->is_object()) {
      r.summary_file = found->value("file", std::string());
      r.summary_pointers = found->value("pointers", std::vector<std::string>{});
    }
    return r;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("job record: ") + e.what());
  }
}

JobRecord PlannedJobRecord(const BatchPlan& plan, const PlannedJob& job) {
  JobRecord r;
  r.id = job.id;
  r.index = job.index;
  r.kind = JobKindName(plan.spec.kind);
  r.base_config = job.base_config;
  for (const auto& o : job.overrides) r.overrides[o.path] = YamlToJson(o.value);
  r.config_key = job.config_key;
  r.config_hash = job.config_hash.empty() ? StableHash(ConfigTextOf(plan, job)) : job.config_hash;
  r.summary_file = plan.spec.result_file;
  for (const auto& column : plan.spec.summary_columns) r.summary_pointers.push_back(column.json_pointer);
  return r;
}

bool SummaryValuesMatch(const JobRecord& record, const BatchPlan& plan) {
  const auto& columns = plan.spec.summary_columns;
  if (record.summary_file != plan.spec.result_file ||
      record.summary_pointers.size() != columns.size() ||
      record.summary_values.size() != columns.size()) {
    return false;
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (record.summary_pointers[c] != columns[c].json_pointer) return false;
  }
  return true;
}

namespace {

// Wire format of EncodeJobOutcome: "FRLQJO1\0", then int32 index, status, exit_code, signal,
// float64 wall_time_s, strings message, finished_utc, host, uint32 count and the summary values;
// integers little-endian (the x86/arm64 hosts MPI batches run on; checked at compile time), a
// string as uint32 length + bytes.
constexpr std::string_view kOutcomeMagic{"FRLQJO1\0", 8};
static_assert(std::endian::native == std::endian::little,
              "EncodeJobOutcome writes native integers as little-endian");

template <typename T>
void Put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}
void PutText(std::string& out, const std::string& text) {
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(text.size()));
  out += text;
}

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    T value;
    std::memcpy(&value, Take(sizeof value).data(), sizeof value);
    return value;
  }
  std::string GetText() {
    const auto length = Get<std::uint32_t>();
    return std::string(Take(length));
  }
  std::string_view Take(std::size_t count) {
    if (count > bytes_.size() - position_) {
      throw std::runtime_error("job outcome message: truncated (" + std::to_string(bytes_.size()) +
                               " bytes)");
    }
    const std::string_view part = bytes_.substr(position_, count);
    position_ += count;
    return part;
  }
  bool AtEnd() const { return position_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t position_ = 0;
};

}  // namespace

std::string EncodeJobOutcome(const JobRecord& record) {
  std::string out;
  out.reserve(64 + record.message.size() + record.host.size() + 16 * record.summary_values.size());
  out += kOutcomeMagic;
  Put<std::int32_t>(out, record.index);
  Put<std::int32_t>(out, static_cast<std::int32_t>(record.status));
  Put<std::int32_t>(out, record.exit_code);
  Put<std::int32_t>(out, record.signal);
  Put<double>(out, record.wall_time_s);
  PutText(out, record.message);
  PutText(out, record.finished_utc);
  PutText(out, record.host);
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(record.summary_values.size()));
  for (const auto& value : record.summary_values) PutText(out, value);
  return out;
}

JobRecord DecodeJobOutcome(std::string_view bytes, const BatchPlan& plan) {
  Reader in(bytes);
  if (in.Take(kOutcomeMagic.size()) != kOutcomeMagic) {
    throw std::runtime_error("job outcome message: not a frlq job outcome (bad magic)");
  }
  const auto index = in.Get<std::int32_t>();
  if (index < 0 || static_cast<std::size_t>(index) >= plan.jobs.size()) {
    throw std::runtime_error("job outcome message: job index " + std::to_string(index) +
                             " outside the plan's " + std::to_string(plan.jobs.size()) + " jobs");
  }
  JobRecord r = PlannedJobRecord(plan, plan.jobs[static_cast<std::size_t>(index)]);
  const auto status = in.Get<std::int32_t>();
  if (status < static_cast<int>(JobStatus::kOk) || status > static_cast<int>(JobStatus::kFailed)) {
    throw std::runtime_error("job outcome message: unknown status " + std::to_string(status));
  }
  r.status = static_cast<JobStatus>(status);
  r.exit_code = in.Get<std::int32_t>();
  r.signal = in.Get<std::int32_t>();
  r.wall_time_s = in.Get<double>();
  r.message = in.GetText();
  r.finished_utc = in.GetText();
  r.host = in.GetText();
  const auto count = in.Get<std::uint32_t>();
  if (count > bytes.size()) throw std::runtime_error("job outcome message: bad value count");
  r.summary_values.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) r.summary_values.push_back(in.GetText());
  if (!in.AtEnd()) throw std::runtime_error("job outcome message: trailing bytes");
  return r;
}

JobRecord MakeJobRecord(const BatchPlan& plan, const PlannedJob& job, const JobOutcome& outcome,
                        bool result_exists) {
  JobRecord r = PlannedJobRecord(plan, job);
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

namespace {

// The whole of a small file with open/read/close (no stream, no stat): nullopt when it cannot
// be opened or read. The resume scan reads one per job, relative to the jobs folder
// (`directory_fd`; AT_FDCWD for a path of its own).
std::optional<std::string> ReadSmallFile(int directory_fd, const char* path) {
  const int fd = ::openat(directory_fd, path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::string text;
  char buffer[16384];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      return std::nullopt;
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

}  // namespace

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
  json result;
  // No columns: nothing to read.
  if (!columns.empty()) {
    if (const std::optional<std::string> text = ReadSmallFile(AT_FDCWD, result_json.c_str())) {
      result = json::parse(*text, nullptr, /*allow_exceptions=*/false);
      if (result.is_discarded()) result = json();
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
  // A job's stderr tail may hold invalid UTF-8: replaced (U+FFFD), so that the record is still
  // written (nlohmann's default is to throw, which left the job without a record).
  WriteFileAtomically(path,
                      record.ToJson().dump(2, ' ', false, json::error_handler_t::replace) + "\n");
}

std::optional<JobRecord> ReadJobRecord(const fs::path& path) {
  return ReadJobRecordAt(AT_FDCWD, path.c_str());
}

std::optional<JobRecord> ReadJobRecordAt(int directory_fd, const char* path) {
  const std::optional<std::string> text = ReadSmallFile(directory_fd, path);
  if (!text) return std::nullopt;
  try {
    return JobRecord::FromJson(json::parse(*text));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace frlq::batch
