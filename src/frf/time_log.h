// Logged time series (CSV) for FRF estimation.
//
// A log is a CSV table: optional comment lines starting with '#', one header line naming the
// columns, then one row of numbers per sample (CRLF and a UTF-8 byte-order mark accepted; files
// at most kMaxCsvFileBytes, core/input_file.h). Columns are found by exact name. Every problem
// throws InputError naming the file, the line and column, the value and what was expected.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

namespace frlq::frf {

struct TimeLog {
  std::string file;
  std::vector<std::string> header;
  /// The requested columns by name, one value per sample.
  std::map<std::string, Eigen::VectorXd> columns;
  Eigen::Index samples() const { return columns.empty() ? 0 : columns.begin()->second.size(); }
};

/// Reads `columns` (names; each must exist) from the log at `path`. `config_file` and
/// `config_key` name where the column names came from, for the missing-column message.
TimeLog ReadTimeLog(const std::string& path, const std::vector<std::string>& columns,
                    const std::string& config_file, const std::string& config_key);
/// As ReadTimeLog, from text labelled `label`.
TimeLog ParseTimeLog(const std::string& text, const std::string& label,
                     const std::vector<std::string>& columns, const std::string& config_file,
                     const std::string& config_key);

}  // namespace frlq::frf
