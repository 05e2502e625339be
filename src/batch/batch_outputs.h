// What a batch writes at the end: summary.csv, batch.json and report.html in its output
// directory.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "batch/batch_engine.h"
#include "batch/batch_plan.h"

namespace frlq::batch {

/// summary.csv: header "id,<parameter columns>,status,exit_code,wall_time_s,<summary columns>",
/// one row per job in index order. Fields are quoted (RFC 4180) when they contain a comma, quote
/// or line break. Everything except wall_time_s is the same for the same batch, locally or
/// under MPI.
std::string SummaryCsvText(const BatchPlan& plan, const BatchSummary& summary);

/// batch.json: name, kind, counts, run mode, columns, every job record and the provenance
/// (batch file path and text, tool version, git commit, date, command line).
nlohmann::json BatchJson(const BatchPlan& plan, const BatchSummary& summary,
                         const std::string& command_line);
/// The text of batch.json: BatchJson(...).dump(2) and a newline (invalid UTF-8 in a string
/// replaced by U+FFFD, where the dump would throw), written without building the document.
std::string BatchJsonText(const BatchPlan& plan, const BatchSummary& summary,
                          const std::string& command_line);

/// The HTML report: counts and provenance, the job table (status as pass/fail badges) and the
/// configured plots (one series per group; non-numeric or missing points left out and counted
/// in the caption).
std::string BatchReportHtml(const BatchPlan& plan, const BatchSummary& summary,
                            const std::string& command_line);

/// Writes the three files atomically into plan.OutputDirectory().
void WriteBatchOutputs(const BatchPlan& plan, const BatchSummary& summary,
                       const std::string& command_line);

/// Number of a summary.csv cell for plotting: a plain number, or a one-element YAML/JSON list
/// of one ("[-0.25]"); nullopt otherwise.
std::optional<double> CellNumber(const std::string& text);

}  // namespace frlq::batch
