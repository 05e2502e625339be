#include "batch/batch_outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/input_error.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "report/html_report.h"

namespace frlq::batch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string FormatSeconds(double seconds) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", seconds);
  return buffer;
}

// Columns of the table of one job, by name: parameters, built-ins and summary columns.
std::map<std::string, std::string> JobColumns(const BatchPlan& plan, const JobRecord& record) {
  std::map<std::string, std::string> columns;
  const PlannedJob& job = plan.jobs[static_cast<std::size_t>(record.index)];
  for (std::size_t c = 0; c < plan.parameter_columns.size(); ++c) {
    columns[plan.parameter_columns[c]] = job.parameter_values[c];
  }
  columns["id"] = record.id;
  columns["status"] = JobStatusName(record.status);
  columns["exit_code"] = std::to_string(record.exit_code);
  columns["wall_time_s"] = FormatSeconds(record.wall_time_s);
  for (std::size_t c = 0; c < plan.spec.summary_columns.size(); ++c) {
    columns[plan.spec.summary_columns[c].name] =
        c < record.summary_values.size() ? record.summary_values[c] : "";
  }
  return columns;
}

report::Plot MakePlot(const BatchPlan& plan, const BatchSummary& summary, const ReportPlot& spec) {
  report::Plot plot;
  plot.title = spec.title.empty() ? spec.y + " against " + spec.x : spec.title;
  plot.x_label = spec.x_label.empty() ? spec.x : spec.x_label;
  plot.y_label = spec.y_label.empty() ? spec.y : spec.y_label;
  struct Points {
    std::vector<std::pair<double, double>> xy;
  };
  std::map<std::string, Points> groups;
  std::vector<std::string> group_order;
  int left_out = 0;
  for (const JobRecord& record : summary.records) {
    const auto columns = JobColumns(plan, record);
    const auto x = CellNumber(columns.at(spec.x));
    const auto y = CellNumber(columns.at(spec.y));
    if (!x || !y) {
      ++left_out;
      continue;
    }
    std::string group = spec.group_by.empty() ? spec.y : columns.at(spec.group_by);
    if (spec.group_by == kBaseConfigKey) group = fs::path(group).stem().string();
    if (!groups.count(group)) group_order.push_back(group);
    groups[group].xy.emplace_back(*x, *y);
  }
  for (const std::string& name : group_order) {
    auto& xy = groups[name].xy;
    std::stable_sort(xy.begin(), xy.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    bool repeated_x = false;
    for (std::size_t i = 1; i < xy.size(); ++i)
      repeated_x = repeated_x || xy[i].first == xy[i - 1].first;
    report::Series series;
    series.label = spec.group_by.empty() ? name : spec.group_by + " = " + name;
    // A line through points sharing an x (other axes vary within the group) would zig-zag.
    series.style =
        repeated_x || xy.size() == 1 ? report::SeriesStyle::kPoints : report::SeriesStyle::kLine;
    for (const auto& [x, y] : xy) {
      series.x.push_back(x);
      series.y.push_back(y);
    }
    plot.series.push_back(std::move(series));
  }
  if (left_out > 0) {
    plot.caption = std::to_string(left_out) + " of " + std::to_string(summary.records.size()) +
                   " jobs left out (missing or non-numeric " + spec.x + " or " + spec.y + ").";
  }
  return plot;
}

}  // namespace

std::optional<double> CellNumber(const std::string& text) {
  std::string t = text;
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') {
    t = t.substr(1, t.size() - 2);
    if (t.find(',') != std::string::npos) return std::nullopt;
  }
  while (!t.empty() && t.front() == ' ') t.erase(t.begin());
  while (!t.empty() && t.back() == ' ') t.pop_back();
  if (t.empty()) return std::nullopt;
  if (t == "true") return 1.0;
  if (t == "false") return 0.0;
  char* end = nullptr;
  const double value = std::strtod(t.c_str(), &end);
  if (!end || *end != '\0' || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string SummaryCsvText(const BatchPlan& plan, const BatchSummary& summary) {
  std::vector<std::string> header = {"id"};
  for (const auto& c : plan.parameter_columns) header.push_back(c);
  for (const char* c : {"status", "exit_code", "wall_time_s"}) header.push_back(c);
  for (const auto& c : plan.spec.summary_columns) header.push_back(c.name);
  std::string out;
  for (std::size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + CsvField(header[i]);
  out += "\n";
  for (const JobRecord& record : summary.records) {
    const auto columns = JobColumns(plan, record);
    for (std::size_t i = 0; i < header.size(); ++i) {
      out += (i ? "," : "") + CsvField(columns.at(header[i]));
    }
    out += "\n";
  }
  return out;
}

namespace {

// Every key of batch.json but "jobs", read from the summary itself (no copy of it without its
// records that a field added later could miss).
json BatchJsonWithoutJobs(const BatchPlan& plan, const BatchSummary& summary,
                          const std::string& command_line) {
  json summary_columns = json::object();
  for (const auto& c : plan.spec.summary_columns) summary_columns[c.name] = c.json_pointer;
  return json{
      {"batch_name", plan.spec.batch_name},
      {"kind", JobKindName(plan.spec.kind)},
      {"jobs_total", summary.records.size()},
      {"ok", summary.ok},
      {"spec_not_met", summary.spec_not_met},
      {"failed", summary.failed},
      {"ran", summary.ran},
      {"reused", summary.reused},
      {"wall_time_s", summary.wall_time_s},
      {"mode", summary.mode},
      {"processes", summary.processes},
      {"parallel_jobs_per_process", summary.parallel_jobs_per_process},
      {"coordinator_jobs", summary.coordinator_jobs},
      {"coordinator_message_cpu_s", summary.coordinator_message_cpu_s},
      {"parameter_columns", plan.parameter_columns},
      {"summary_columns", summary_columns},
      {"provenance", Provenance::Now(command_line, plan.spec.file, plan.spec.text).ToJson()}};
}

}  // namespace

json BatchJson(const BatchPlan& plan, const BatchSummary& summary,
               const std::string& command_line) {
  // Built by moves: an initializer list would copy every record once more (a resume of 10,000
  // jobs spent most of its output time copying them).
  json jobs = json::array();
  jobs.get_ref<json::array_t&>().reserve(summary.records.size());
  for (const auto& r : summary.records) {
    json j = r.ToJson();
    j["reused"] = r.reused;
    jobs.push_back(std::move(j));
  }
  json batch = BatchJsonWithoutJobs(plan, summary, command_line);
  batch["jobs"] = std::move(jobs);
  return batch;
}

namespace {

// batch.json is written without building its JSON document: for 10,000 records the document
// (a std::map per record) and its dump took ~0.15 s, most of a resume's output time. The writer
// below produces the same text as nlohmann's dump(2) of BatchJson, except that invalid UTF-8 is
// replaced by U+FFFD where the dump would throw (batch_outputs_test compares them on random
// summaries).

// A JSON string as nlohmann writes it (ensure_ascii off): the escapes \" \\ \b \f \n \r \t,
// other control characters as \u00xx; text with bytes >= 0x80 goes through nlohmann (UTF-8
// checked, invalid sequences replaced).
void AppendJsonString(std::string& out, const std::string& text) {
  for (const char c : text) {
    if (static_cast<unsigned char>(c) >= 0x80) {
      out += json(text).dump(-1, ' ', false, json::error_handler_t::replace);
      return;
    }
  }
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
          out += escaped;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void AppendIndent(std::string& out, int indent) { out.append(static_cast<std::size_t>(indent), ' '); }

// `value` as dump(2) writes it when it starts at nesting depth indent / 2.
void AppendJson(std::string& out, const json& value, int indent) {
  switch (value.type()) {
    case json::value_t::object: {
      if (value.empty()) {
        out += "{}";
        return;
      }
      out += "{\n";
      bool first = true;
      for (const auto& [key, element] : value.items()) {
        if (!first) out += ",\n";
        first = false;
        AppendIndent(out, indent + 2);
        AppendJsonString(out, key);
        out += ": ";
        AppendJson(out, element, indent + 2);
      }
      out += "\n";
      AppendIndent(out, indent);
      out += "}";
      return;
    }
    case json::value_t::array: {
      if (value.empty()) {
        out += "[]";
        return;
      }
      out += "[\n";
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (i > 0) out += ",\n";
        AppendIndent(out, indent + 2);
        AppendJson(out, value[i], indent + 2);
      }
      out += "\n";
      AppendIndent(out, indent);
      out += "]";
      return;
    }
    case json::value_t::string:
      AppendJsonString(out, value.get_ref<const std::string&>());
      return;
    default:  // numbers (nlohmann's shortest round-trip form), booleans, null
      out += value.dump();
      return;
  }
}

void AppendStrings(std::string& out, const std::vector<std::string>& texts, int indent) {
  if (texts.empty()) {
    out += "[]";
    return;
  }
  out += "[\n";
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (i > 0) out += ",\n";
    AppendIndent(out, indent + 2);
    AppendJsonString(out, texts[i]);
  }
  out += "\n";
  AppendIndent(out, indent);
  out += "]";
}

// One job of batch.json: JobRecord::ToJson plus "reused", keys in nlohmann's (sorted) order.
void AppendRecord(std::string& out, const JobRecord& r, int indent) {
  const int inner = indent + 2;
  auto key = [&](const char* name, bool first = false) {
    if (!first) out += ",\n";
    AppendIndent(out, inner);
    out += '"';
    out += name;
    out += "\": ";
  };
  out += "{\n";
  key("base_config", true);
  AppendJsonString(out, r.base_config);
  key("config_hash");
  AppendJsonString(out, r.config_hash);
  key("config_key");
  AppendJsonString(out, r.config_key);
  key("exit_code");
  out += std::to_string(r.exit_code);
  key("finished_utc");
  AppendJsonString(out, r.finished_utc);
  key("host");
  AppendJsonString(out, r.host);
  key("id");
  AppendJsonString(out, r.id);
  key("index");
  out += std::to_string(r.index);
  key("kind");
  AppendJsonString(out, r.kind);
  key("message");
  AppendJsonString(out, r.message);
  key("overrides");
  AppendJson(out, r.overrides, inner);
  key("reused");
  out += r.reused ? "true" : "false";
  key("signal");
  out += std::to_string(r.signal);
  key("status");
  AppendJsonString(out, JobStatusName(r.status));
  key("summary_source");
  out += "{\n";
  AppendIndent(out, inner + 2);
  out += "\"file\": ";
  AppendJsonString(out, r.summary_file);
  out += ",\n";
  AppendIndent(out, inner + 2);
  out += "\"pointers\": ";
  AppendStrings(out, r.summary_pointers, inner + 2);
  out += "\n";
  AppendIndent(out, inner);
  out += "}";
  key("summary_values");
  AppendStrings(out, r.summary_values, inner);
  key("wall_time_s");
  out += json(r.wall_time_s).dump();
  out += "\n";
  AppendIndent(out, indent);
  out += "}";
}

}  // namespace

std::string BatchJsonText(const BatchPlan& plan, const BatchSummary& summary,
                          const std::string& command_line) {
  // Everything but the jobs through nlohmann, with a placeholder the records replace. It is
  // found with the line break and indentation before the top-level key: a string value cannot
  // hold a raw line break (the dump escapes it), so nothing else matches.
  json head = BatchJsonWithoutJobs(plan, summary, command_line);
  constexpr const char* kPlaceholder = "frlq-batch-json-jobs-placeholder";
  head["jobs"] = kPlaceholder;
  const std::string text = head.dump(2, ' ', false, json::error_handler_t::replace);
  const std::string line = std::string("\n  \"jobs\": ");
  const std::string quoted = line + "\"" + kPlaceholder + "\"";
  const std::size_t at = text.find(quoted);
  Require(at != std::string::npos, "BatchJsonText: placeholder not found");
  std::string out;
  out.reserve(text.size() + 700 * summary.records.size());
  out.append(text, 0, at);
  out += line;
  if (summary.records.empty()) {
    out += "[]";
  } else {
    out += "[\n";
    for (std::size_t i = 0; i < summary.records.size(); ++i) {
      if (i > 0) out += ",\n";
      AppendIndent(out, 4);
      AppendRecord(out, summary.records[i], 4);
    }
    out += "\n  ]";
  }
  out.append(text, at + quoted.size());
  out += "\n";
  return out;
}

std::string BatchReportHtml(const BatchPlan& plan, const BatchSummary& summary,
                            const std::string& command_line) {
  report::HtmlReport html("Batch " + plan.spec.batch_name);
  html.AddParagraph(summary.BriefReport() + ".");
  const Provenance provenance = Provenance::Now(command_line, plan.spec.file, plan.spec.text);
  html.AddKeyValueList("Provenance", {{"batch file", plan.spec.file},
                                      {"kind", JobKindName(plan.spec.kind)},
                                      {"frlq version", provenance.version},
                                      {"git commit", provenance.git_commit},
                                      {"build type", provenance.build_type},
                                      {"date (UTC)", provenance.date_utc},
                                      {"command line", command_line}});
  for (const ReportPlot& spec : plan.spec.report) html.AddPlot(MakePlot(plan, summary, spec));

  report::Table table;
  table.title = "Jobs";
  table.headers = {"id"};
  for (const auto& c : plan.parameter_columns) table.headers.push_back(c);
  for (const char* c : {"status", "exit_code", "wall_time_s"}) table.headers.push_back(c);
  for (const auto& c : plan.spec.summary_columns) table.headers.push_back(c.name);
  for (const JobRecord& record : summary.records) {
    const auto columns = JobColumns(plan, record);
    std::vector<report::TableCell> row;
    for (const auto& h : table.headers) {
      if (h == "status") {
        row.push_back(record.status == JobStatus::kOk ? report::TableCell::Pass("ok")
                                                      : report::TableCell::Fail(columns.at(h)));
      } else {
        row.emplace_back(columns.at(h));
      }
    }
    table.rows.push_back(std::move(row));
  }
  html.AddTable(std::move(table));
  html.AddPreformatted("Batch file " + plan.spec.file, plan.spec.text);
  return html.Render();
}

void WriteBatchOutputs(const BatchPlan& plan, const BatchSummary& summary,
                       const std::string& command_line) {
  const fs::path out = plan.OutputDirectory();
  WriteFileAtomically(out / "summary.csv", SummaryCsvText(plan, summary));
  WriteFileAtomically(out / "batch.json", BatchJsonText(plan, summary, command_line));
  WriteFileAtomically(out / "report.html", BatchReportHtml(plan, summary, command_line));
}

}  // namespace frlq::batch
