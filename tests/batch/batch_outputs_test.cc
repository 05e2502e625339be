// summary.csv, batch.json, the HTML report and the progress line.
#include "batch/batch_outputs.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include "core/result_directory.h"

namespace frlq::batch {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const std::string kBase = std::string(FRLQ_SOURCE_DIR) + "/tests/data/batch/base_config.yaml";

BatchPlan Plan() {
  return PlanBatch(ParseBatchSpec(
      "batch_name: t\nkind: evaluate\nbase_config: " + kBase +
          "\noutput_directory: /tmp/frlq_batch_outputs_test\n"
          "sweep: {models.carriage_offsets_m: [[-0.25], [0.25]], optimizer.backend: [nlopt, "
          "ipopt]}\n"
          "summary_columns: {value: /value, note: /note}\n"
          "report: [{x: models.carriage_offsets_m, y: value, group_by: optimizer.backend}]\n",
      "outputs.yaml"));
}

BatchSummary Summary(const BatchPlan& plan) {
  BatchSummary summary;
  for (const PlannedJob& job : plan.jobs) {
    JobRecord r;
    r.id = job.id;
    r.index = job.index;
    r.status = job.index == 3 ? JobStatus::kFailed : JobStatus::kOk;
    r.exit_code = job.index == 3 ? 3 : 0;
    r.wall_time_s = 0.5;
    r.summary_values = {job.index == 3 ? "" : std::to_string(job.index + 1), "a, \"quoted\" note"};
    summary.records.push_back(r);
  }
  CountRecords(summary);
  return summary;
}

TEST(SummaryCsv, HeaderRowsAndQuoting) {
  const BatchPlan plan = Plan();
  const std::string csv = SummaryCsvText(plan, Summary(plan));
  std::istringstream lines(csv);
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  EXPECT_EQ(header,
            "id,base_config,models.carriage_offsets_m,optimizer.backend,status,exit_code,"
            "wall_time_s,value,note");
  EXPECT_EQ(first, "0000-carriage_offsets_m_-0.25-backend_nlopt," + kBase +
                       ",[-0.25],nlopt,ok,0,0.500,1,\"a, \"\"quoted\"\" note\"");
  EXPECT_NE(csv.find(",failed,3,0.500,,"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
}

TEST(SummaryCsv, CellNumbers) {
  EXPECT_EQ(CellNumber("1.5"), 1.5);
  EXPECT_EQ(CellNumber("[-0.25]"), -0.25);
  EXPECT_EQ(CellNumber("true"), 1.0);
  EXPECT_FALSE(CellNumber("[1, 2]"));
  EXPECT_FALSE(CellNumber(""));
  EXPECT_FALSE(CellNumber("nlopt"));
  EXPECT_FALSE(CellNumber("1.5x"));
}

TEST(BatchJson, CountsJobsAndProvenance) {
  const BatchPlan plan = Plan();
  const json j = BatchJson(plan, Summary(plan), "frlq batch outputs.yaml");
  EXPECT_EQ(j["batch_name"], "t");
  EXPECT_EQ(j["kind"], "evaluate");
  EXPECT_EQ(j["jobs_total"], 4);
  EXPECT_EQ(j["ok"], 3);
  EXPECT_EQ(j["failed"], 1);
  EXPECT_EQ(j["jobs"].size(), 4u);
  EXPECT_EQ(j["summary_columns"]["value"], "/value");
  EXPECT_EQ(j["provenance"]["config_text"], plan.spec.text);
  EXPECT_EQ(j["provenance"]["command_line"], "frlq batch outputs.yaml");
  EXPECT_FALSE(j["provenance"]["git_commit"].get<std::string>().empty());
}

// batch.json is written by its own serializer (BatchJsonText, no JSON document built); its text
// must be nlohmann's dump(2) of BatchJson, byte for byte. Property over 20 random summaries of
// 0-12 records: strings with quotes, backslashes, every control character class, DEL, UTF-8 of
// 2-4 bytes, empty strings; overrides nested objects/arrays of strings, integers, negative and
// tiny and huge doubles, booleans and null; 0-3 summary values and pointers; wall times from 0
// to 1e6 s. The provenance date is the only field allowed to differ (two clock reads).
std::string RandomText(std::mt19937& rng) {
  static const std::vector<std::string> kPieces = {
      "a",  "Z9", " ", "\"", "\\", "\n", "\t", "\r", "\b", "\f", std::string(1, '\x01'),
      std::string(1, '\x1f'), "\x7f", "\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x98\x80", "/", "{}", ":", ","};
  std::string text;
  const int n = std::uniform_int_distribution<int>(0, 6)(rng);
  for (int i = 0; i < n; ++i) {
    text += kPieces[std::uniform_int_distribution<std::size_t>(0, kPieces.size() - 1)(rng)];
  }
  return text;
}

json RandomValue(std::mt19937& rng, int depth) {
  switch (std::uniform_int_distribution<int>(0, depth > 0 ? 7 : 5)(rng)) {
    case 0:
      return RandomText(rng);
    case 1:
      return std::uniform_int_distribution<long long>(-1000000000000LL, 1000000000000LL)(rng);
    case 2:
      return std::uniform_real_distribution<double>(-1.0, 1.0)(rng) *
             std::pow(10.0, std::uniform_int_distribution<int>(-12, 12)(rng));
    case 3:
      return std::uniform_int_distribution<int>(0, 1)(rng) == 1;
    case 4:
      return nullptr;
    case 5:
      return 0.25;
    case 6: {
      json array = json::array();
      const int n = std::uniform_int_distribution<int>(0, 3)(rng);
      for (int i = 0; i < n; ++i) array.push_back(RandomValue(rng, depth - 1));
      return array;
    }
    default: {
      json object = json::object();
      const int n = std::uniform_int_distribution<int>(0, 3)(rng);
      for (int i = 0; i < n; ++i) object[RandomText(rng) + "k"] = RandomValue(rng, depth - 1);
      return object;
    }
  }
}

std::string WithoutDate(std::string text) {
  const std::string key = "\"date_utc\": \"";
  const auto at = text.find(key);
  if (at != std::string::npos) text.erase(at + key.size(), 20);  // 2026-12-17T16:00:00Z
  return text;
}

TEST(BatchJson, TextEqualsTheDumpOfTheDocumentOnRandomSummaries) {
  const BatchPlan plan = Plan();
  std::mt19937 rng(20261217);
  for (int draw = 0; draw < 20; ++draw) {
    BatchSummary summary;
    const int count = std::uniform_int_distribution<int>(0, 12)(rng);
    for (int i = 0; i < count; ++i) {
      JobRecord r;
      r.id = RandomText(rng);
      r.index = std::uniform_int_distribution<int>(0, 100000)(rng);
      r.kind = RandomText(rng);
      r.base_config = RandomText(rng);
      r.overrides = json::object();
      const int overrides = std::uniform_int_distribution<int>(0, 3)(rng);
      for (int o = 0; o < overrides; ++o) r.overrides[RandomText(rng) + "p"] = RandomValue(rng, 2);
      r.config_hash = RandomText(rng);
      r.config_key = RandomText(rng);
      r.status = static_cast<JobStatus>(std::uniform_int_distribution<int>(0, 2)(rng));
      r.exit_code = std::uniform_int_distribution<int>(-1, 255)(rng);
      r.signal = std::uniform_int_distribution<int>(0, 64)(rng);
      r.message = RandomText(rng) + RandomText(rng);
      r.wall_time_s = std::uniform_int_distribution<int>(0, 3)(rng) == 0
                          ? 0.0
                          : std::uniform_real_distribution<double>(0.0, 1e6)(rng);
      r.finished_utc = RandomText(rng);
      r.host = RandomText(rng);
      const int values = std::uniform_int_distribution<int>(0, 3)(rng);
      for (int v = 0; v < values; ++v) r.summary_values.push_back(RandomText(rng));
      r.summary_file = RandomText(rng);
      const int pointers = std::uniform_int_distribution<int>(0, 3)(rng);
      for (int v = 0; v < pointers; ++v) r.summary_pointers.push_back("/" + RandomText(rng));
      r.reused = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
      summary.records.push_back(std::move(r));
    }
    CountRecords(summary);
    summary.wall_time_s = std::uniform_real_distribution<double>(0.0, 100.0)(rng);
    const std::string command = "frlq batch " + RandomText(rng);
    const std::string fast = BatchJsonText(plan, summary, command);
    const std::string reference = BatchJson(plan, summary, command).dump(2) + "\n";
    ASSERT_EQ(WithoutDate(fast), WithoutDate(reference)) << "draw " << draw;
    EXPECT_EQ(json::parse(fast)["jobs"].size(), static_cast<std::size_t>(count));
  }
}

// Invalid UTF-8 (a job's stderr may hold any bytes) is replaced, never an exception that would
// lose batch.json or the job's record.
TEST(BatchJson, InvalidUtf8IsReplaced) {
  const BatchPlan plan = Plan();
  BatchSummary summary = Summary(plan);
  summary.records[1].message = "bad \xff\xfe bytes";
  const json j = json::parse(BatchJsonText(plan, summary, "cmd"));
  EXPECT_EQ(j["jobs"][1]["message"], "bad \xef\xbf\xbd\xef\xbf\xbd bytes");
  const fs::path record = fs::temp_directory_path() /
                          ("frlq_batch_utf8_" + std::to_string(::getpid()) + ".json");
  WriteJobRecord(record, summary.records[1]);
  const auto back = ReadJobRecord(record);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->message, "bad \xef\xbf\xbd\xef\xbf\xbd bytes");
  fs::remove(record);
}

TEST(BatchReport, JobTableAndGroupedPlot) {
  const BatchPlan plan = Plan();
  const std::string html = BatchReportHtml(plan, Summary(plan), "frlq batch outputs.yaml");
  EXPECT_NE(html.find("Batch t"), std::string::npos);
  EXPECT_NE(html.find("status-pass"), std::string::npos);
  EXPECT_NE(html.find("status-fail"), std::string::npos);
  EXPECT_NE(html.find("optimizer.backend = nlopt"), std::string::npos);
  EXPECT_NE(html.find("optimizer.backend = ipopt"), std::string::npos);
  // The failed job has no value: left out of the plot, and the caption says so.
  EXPECT_NE(html.find("1 of 4 jobs left out"), std::string::npos);
  EXPECT_NE(html.find("frlq-chart"), std::string::npos);
}

TEST(BatchOutputs, WritesTheThreeFilesAtomically) {
  const BatchPlan plan = Plan();
  fs::remove_all(plan.OutputDirectory());
  WriteBatchOutputs(plan, Summary(plan), "cmd");
  for (const char* name : {"summary.csv", "batch.json", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(plan.OutputDirectory() / name)) << name;
  }
  for (const auto& entry : fs::directory_iterator(plan.OutputDirectory())) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
  EXPECT_EQ(ReadWholeFile(plan.OutputDirectory() / "summary.csv"),
            SummaryCsvText(plan, Summary(plan)));
  fs::remove_all(plan.OutputDirectory());
}

TEST(ProgressReporter, CountsAndThrottles) {
  std::ostringstream log;
  ProgressOptions options;
  options.style = ProgressStyle::kLog;
  options.log_interval_s = 1e6;  // nothing until Finish
  ProgressReporter progress(5, 2, log, options);
  progress.JobFinished(false);
  progress.JobFinished(true);
  EXPECT_EQ(log.str(), "");
  EXPECT_EQ(progress.Line().rfind("batch: 4/5 done, 1 failed, ", 0), 0u) << progress.Line();
  progress.Finish();
  EXPECT_EQ(log.str().rfind("batch: 4/5 done, 1 failed", 0), 0u) << log.str();
  EXPECT_EQ(log.str().back(), '\n');
}

TEST(ProgressReporter, TerminalStyleRedrawsOneLine) {
  std::ostringstream terminal;
  ProgressOptions options;
  options.style = ProgressStyle::kTerminal;
  options.terminal_interval_s = 1e-9;
  ProgressReporter progress(2, 0, terminal, options);
  progress.JobFinished(false);
  progress.JobFinished(false);
  progress.Finish();
  const std::string text = terminal.str();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);  // only the final line ends
  EXPECT_NE(text.find("2/2 done"), std::string::npos);
}

TEST(ProgressReporter, NoneStylePrintsNothing) {
  std::ostringstream out;
  ProgressOptions options;
  options.style = ProgressStyle::kNone;
  ProgressReporter progress(1, 0, out, options);
  progress.JobFinished(false);
  progress.Finish();
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace frlq::batch
