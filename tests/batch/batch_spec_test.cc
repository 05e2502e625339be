// Batch-file parsing: the accepted format and the errors (which must name file, key and value).
#include "batch/batch_spec.h"

#include <gtest/gtest.h>

#include <string>

#include "core/input_error.h"

namespace frlq::batch {
namespace {

const char* const kValid = R"(
batch_name: stroke_sweep
kind: tune
base_config: tests/data/batch/base_config.yaml
output_directory: /tmp/out
jobs:
  - {name: centre, overrides: {models.carriage_offsets_m: [0.0]}}
  - {name: other, base_config: b.yaml}
sweep:
  models.carriage_offsets_m: [[-0.25], [0.0], [0.25]]
  optimizer.seed: [1, 2]
summary_columns:
  value: /value
  spec_met: /spec_met
report:
  - {x: models.carriage_offsets_m, y: value, group_by: optimizer.seed, title: T}
)";

// Parses `text` and returns the InputError message (fails the test when none is thrown).
std::string ErrorOf(const std::string& text) {
  try {
    ParseBatchSpec(text, "sweep.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

TEST(BatchSpec, ParsesEveryField) {
  const BatchSpec spec = ParseBatchSpec(kValid, "sweep.yaml");
  EXPECT_EQ(spec.batch_name, "stroke_sweep");
  EXPECT_EQ(spec.kind, JobKind::kTune);
  EXPECT_EQ(spec.base_config, "tests/data/batch/base_config.yaml");
  EXPECT_EQ(spec.output_directory, "/tmp/out");
  ASSERT_EQ(spec.jobs.size(), 2u);
  EXPECT_EQ(spec.jobs[0].name, "centre");
  ASSERT_EQ(spec.jobs[0].overrides.size(), 1u);
  EXPECT_EQ(spec.jobs[0].overrides[0].path, "models.carriage_offsets_m");
  EXPECT_TRUE(spec.jobs[0].overrides[0].value.IsSequence());
  EXPECT_EQ(spec.jobs[1].base_config, "b.yaml");
  ASSERT_EQ(spec.sweep.size(), 2u);
  EXPECT_EQ(spec.sweep[0].path, "models.carriage_offsets_m");  // file order kept
  EXPECT_EQ(spec.sweep[0].values.size(), 3u);
  EXPECT_EQ(spec.sweep[1].values[1].Scalar(), "2");
  ASSERT_EQ(spec.summary_columns.size(), 2u);
  EXPECT_EQ(spec.summary_columns[0].name, "value");
  EXPECT_EQ(spec.summary_columns[1].json_pointer, "/spec_met");
  ASSERT_EQ(spec.report.size(), 1u);
  EXPECT_EQ(spec.report[0].group_by, "optimizer.seed");
  EXPECT_EQ(spec.report[0].title, "T");
  EXPECT_EQ(spec.text, kValid);
}

TEST(BatchSpec, KindNames) {
  EXPECT_EQ(JobKindName(JobKind::kTune), "tune");
  EXPECT_EQ(JobKindName(JobKind::kEvaluate), "evaluate");
  EXPECT_EQ(JobKindName(JobKind::kIdentify), "identify");
}

TEST(BatchSpec, UnknownTopLevelKeyNamesFileAndKey) {
  const std::string message =
      ErrorOf("batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\nsweeep: {}\n");
  EXPECT_NE(message.find("sweep.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("sweeep"), std::string::npos) << message;
}

TEST(BatchSpec, BadKindNamesValueAndChoices) {
  const std::string message =
      ErrorOf("batch_name: a\nkind: optimise\nbase_config: x\noutput_directory: o\n");
  EXPECT_NE(message.find("optimise"), std::string::npos) << message;
  EXPECT_NE(message.find("evaluate"), std::string::npos) << message;
}

TEST(BatchSpec, MissingRequiredKeys) {
  EXPECT_NE(ErrorOf("kind: tune\nbase_config: x\noutput_directory: o\n").find("batch_name"),
            std::string::npos);
  EXPECT_NE(ErrorOf("batch_name: a\nkind: tune\nbase_config: x\n").find("output_directory"),
            std::string::npos);
  // No base config anywhere.
  EXPECT_NE(ErrorOf("batch_name: a\nkind: tune\noutput_directory: o\n").find("base_config"),
            std::string::npos);
  EXPECT_NE(ErrorOf("batch_name: a\nkind: tune\noutput_directory: o\nsweep: {a.b: [1]}\n")
                .find("base_config"),
            std::string::npos);
}

TEST(BatchSpec, SweptBaseConfigReplacesTheTopLevelOne) {
  const BatchSpec spec = ParseBatchSpec(
      "batch_name: a\nkind: evaluate\noutput_directory: o\nsweep: {base_config: [x.yaml, "
      "y.yaml]}\n",
      "f.yaml");
  ASSERT_EQ(spec.sweep.size(), 1u);
  EXPECT_EQ(spec.sweep[0].path, kBaseConfigKey);
  EXPECT_TRUE(spec.base_config.empty());
}

TEST(BatchSpec, EmptyOrScalarSweepAxisIsAnError) {
  const std::string head = "batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\n";
  EXPECT_NE(ErrorOf(head + "sweep: {optimizer.seed: []}\n").find("sweep.optimizer.seed"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "sweep: {optimizer.seed: 3}\n").find("non-empty list"),
            std::string::npos);
}

TEST(BatchSpec, OutputDirectoryCannotBeOverridden) {
  const std::string head = "batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\n";
  EXPECT_NE(ErrorOf(head + "sweep: {output_directory: [a, b]}\n").find("output_directory"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "jobs: [{name: j, overrides: {output_directory: a}}]\n")
                .find("jobs[0].overrides.output_directory"),
            std::string::npos);
}

TEST(BatchSpec, OutputKeyAndResultFile) {
  const BatchSpec defaults = ParseBatchSpec(
      "batch_name: a\nkind: evaluate\nbase_config: x\noutput_directory: o\n", "f.yaml");
  EXPECT_EQ(defaults.output_key, "output_directory");
  EXPECT_EQ(defaults.result_file, "result.json");
  const std::string head =
      "batch_name: a\nkind: evaluate\nbase_config: x\noutput_directory: o\n"
      "output_key: output\nresult_file: metrics.json\n";
  const BatchSpec spec = ParseBatchSpec(head, "f.yaml");
  EXPECT_EQ(spec.output_key, "output");
  EXPECT_EQ(spec.result_file, "metrics.json");
  // The output key may then not be overridden, output_directory may.
  EXPECT_NE(ErrorOf(head + "sweep: {output: [a, b]}\n").find("sweep.output"), std::string::npos);
  EXPECT_NO_THROW(ParseBatchSpec(head + "sweep: {output_directory: [a]}\n", "f.yaml"));
  EXPECT_NE(ErrorOf("batch_name: a\nkind: evaluate\nbase_config: x\noutput_directory: o\n"
                    "result_file: ../escape.json\n")
                .find("result_file"),
            std::string::npos);
}

TEST(BatchSpec, InvalidPathsAndNames) {
  const std::string head = "batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\n";
  EXPECT_NE(ErrorOf(head + "sweep: {'a..b': [1]}\n").find("a..b"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "jobs: [{name: 'bad name'}]\n").find("bad name"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "jobs: [{name: j}, {name: j}]\n").find("not used before"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "jobs: [{name: j, extra: 1}]\n").find("extra"), std::string::npos);
  EXPECT_NE(ErrorOf("batch_name: 'a b'\nkind: tune\nbase_config: x\noutput_directory: o\n")
                .find("batch_name"),
            std::string::npos);
}

TEST(BatchSpec, InvalidJsonPointer) {
  const std::string message = ErrorOf(
      "batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\n"
      "summary_columns: {v: 'no/leading/slash'}\n");
  EXPECT_NE(message.find("summary_columns.v"), std::string::npos) << message;
  EXPECT_NE(message.find("JSON pointer"), std::string::npos) << message;
}

TEST(BatchSpec, SummaryColumnMayNotShadowABuiltInColumn) {
  EXPECT_NE(ErrorOf("batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\n"
                    "summary_columns: {status: /s}\n")
                .find("status"),
            std::string::npos);
}

TEST(BatchSpec, ReportMustNameKnownColumns) {
  const std::string message = ErrorOf(
      "batch_name: a\nkind: tune\nbase_config: x\noutput_directory: o\n"
      "sweep: {optimizer.seed: [1, 2]}\nsummary_columns: {v: /v}\n"
      "report: [{x: optimizer.sed, y: v}]\n");
  EXPECT_NE(message.find("optimizer.sed"), std::string::npos) << message;
  EXPECT_NE(message.find("optimizer.seed"), std::string::npos) << message;  // lists the known
}

TEST(BatchSpec, InvalidYamlNamesTheFile) {
  EXPECT_NE(ErrorOf("batch_name: [unclosed\n").find("sweep.yaml"), std::string::npos);
}

TEST(BatchSpec, LoadMissingFileIsAnInputError) {
  EXPECT_THROW(LoadBatchSpec("/nonexistent/batch.yaml"), InputError);
}

}  // namespace
}  // namespace frlq::batch
