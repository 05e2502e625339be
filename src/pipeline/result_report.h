// A report built from existing result folders (`frlq report DIR... [--output OUT]`): reads what
// the commands wrote -- result.json, fit.json, batch.json, run.json and their CSVs -- and
// re-runs nothing (no simulation, no fit, no tuning; only the input weight's frequency response
// is evaluated from the design parameters the result states).
//
// Sections per folder kind (docs/report.md):
//   identify  status and fit quality; identified parameters with standard deviations, bounds and
//             identifiability; the identifiability verdict of every direction and the determined
//             combinations; data vs model and the fit residuals against frequency
//             (residuals.csv); warnings
//   tune      status, objective and optimizer; the design x spec-item matrix over the truth
//             models (pipeline/spec_matrix.h); design parameters, gains and input weight
//             (pipeline/design_summary.h); the worst case; the nonlinear verification
//   evaluate  the matrix over models x designs; parameters, gains, weights; step responses and
//             the tracking error against the settling band (step_responses.csv); the nonlinear
//             verification
//   batch     job counts and the summary table (summary.csv) with status badges
//   run       the matrix of run.json's designs (the run's own report.html has the plots)
// The spec's limits (for margins and the settling band) are read from the problem folder the
// result names (<problem>/spec.yaml) when it loads; otherwise the matrix shows result.json's
// verdicts with "limit unknown".
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/spec.h"
#include "report/html_report.h"

namespace frlq {

enum class ResultFolderKind { kIdentify, kTune, kEvaluate, kBatch, kRun };
const char* ToString(ResultFolderKind kind);

struct ResultFolder {
  std::filesystem::path path;
  /// Shown in headings and captions instead of `path` when set (`frlq run` reads its steps'
  /// staged folders but names their final place).
  std::filesystem::path display_path;
  ResultFolderKind kind = ResultFolderKind::kTune;
  std::filesystem::path result_file;  ///< the JSON read: fit.json, result.json, batch.json, run.json
  nlohmann::json result;
};

/// Reads a result folder. Throws InputError (exit 2) naming the path when it does not exist, is
/// not a folder, is not one of frlq's result folders (result_directory.h), is a result of
/// another kind (frf, excite, export: no report sections), or when its JSON is not valid.
ResultFolder ReadResultFolder(const std::filesystem::path& folder);

/// The spec of the problem a result names ("problem" key), when it loads; nullopt otherwise.
std::optional<Spec> SpecOfResult(const ResultFolder& folder);

/// Appends the folder's sections (see the file comment) under a level-1 heading naming the
/// folder. Throws InputError naming the file and key when a key the section needs is missing
/// or has the wrong type.
void AddResultFolderSections(report::HtmlReport& page, const ResultFolder& folder);

/// Only the identification fit and the nonlinear verification of a folder (what `frlq run`
/// adds to its report, whose other sections are computed live), under level-2 headings:
/// identify -> the identify sections; tune/evaluate -> the nonlinear verification, when the
/// result has one (nothing otherwise).
void AddFitAndNonlinearSections(report::HtmlReport& page, const ResultFolder& folder);

/// Version of report.json's layout (schema "frlq.report").
inline constexpr int kReportResultSchemaVersion = 1;

struct ResultReportRequest {
  /// Result folders to read, in page order; at least one, each once.
  std::vector<std::string> folders;
  /// Where report.html and report.json go: a new folder or a previous `frlq report` output
  /// (report.json with schema frlq.report); never one of `folders` or another command's result.
  /// Empty: <first folder>_report beside it.
  std::string output_directory;
  /// Page title; empty: "frlq report: <folder names>".
  std::string title;

  /// output_directory, or its default.
  std::string output() const;
};

/// `frlq report`: checks the output (refused: one of the inputs, another command's result
/// folder, and everything result_directory.h refuses) and locks it, reads every folder (errors
/// above), then writes <output>/report.html and report.json (sources, provenance) atomically.
/// Nothing is written when any check fails. Returns the report's path. Throws InputError.
std::string WriteResultReport(const ResultReportRequest& request, const std::string& command_line);

/// A page with an overview table (folder, kind, status, git commit, date) and every folder's
/// sections, in the order given.
report::HtmlReport BuildResultReport(const std::vector<ResultFolder>& folders,
                                     const std::string& title);

}  // namespace frlq
