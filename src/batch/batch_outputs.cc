#include "batch/batch_outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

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

json BatchJson(const BatchPlan& plan, const BatchSummary& summary,
               const std::string& command_line) {
  json jobs = json::array();
  for (const auto& r : summary.records) {
    json j = r.ToJson();
    j["reused"] = r.reused;
    jobs.push_back(j);
  }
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
      {"parameter_columns", plan.parameter_columns},
      {"summary_columns", summary_columns},
      {"jobs", jobs},
      {"provenance", Provenance::Now(command_line, plan.spec.file, plan.spec.text).ToJson()}};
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
  WriteFileAtomically(out / "batch.json", BatchJson(plan, summary, command_line).dump(2) + "\n");
  WriteFileAtomically(out / "report.html", BatchReportHtml(plan, summary, command_line));
}

}  // namespace frlq::batch
