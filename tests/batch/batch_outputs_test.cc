// summary.csv, batch.json, the HTML report and the progress line.
#include "batch/batch_outputs.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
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
