#include "frf/time_log.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "core/input_error.h"
#include "core/input_file.h"

namespace frlq::frf {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

}  // namespace

TimeLog ParseTimeLog(const std::string& input, const std::string& label,
                     const std::vector<std::string>& columns, const std::string& config_file,
                     const std::string& config_key) {
  const std::string_view text = WithoutByteOrderMark(input);
  TimeLog log;
  log.file = label;
  std::vector<int> index;
  std::vector<std::vector<double>> values(columns.size());
  std::size_t position = 0;
  int line_number = 0;
  bool have_header = false;
  while (position < text.size()) {
    const std::size_t end = text.find('\n', position);
    std::string_view line = text.substr(position, end == std::string_view::npos ? std::string_view::npos : end - position);
    position = end == std::string_view::npos ? text.size() : end + 1;
    ++line_number;
    line = Trim(line);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = Split(line);
    if (!have_header) {
      have_header = true;
      for (const auto& f : fields) log.header.emplace_back(f);
      for (const std::string& name : columns) {
        int found = -1;
        for (std::size_t i = 0; i < log.header.size(); ++i) {
          if (log.header[i] == name) found = static_cast<int>(i);
        }
        if (found < 0) {
          // The header is the user's text: each name cut to an excerpt (whose escapes, \x00
          // for a NUL, take up to 4 bytes per character), and the list stops at
          // kMaxListedBytes (a header line of 100,000 bytes must not become the message).
          constexpr std::size_t kMaxListedBytes = 600;
          std::string list;
          std::size_t listed = 0;
          for (const std::string& h : log.header) {
            const std::string piece = (listed == 0 ? "" : ", ") + QuoteExcerpt(h, 40);
            if (list.size() + piece.size() > kMaxListedBytes) break;
            list += piece;
            ++listed;
          }
          if (listed < log.header.size()) {
            list += (listed == 0 ? "" : ", ") + std::string("... (") +
                    std::to_string(log.header.size()) + " columns)";
          }
          throw InputError(config_file, config_key, name,
                           "a column of " + label + " (its header has: " + list + ")");
        }
        index.push_back(found);
      }
      continue;
    }
    if (fields.size() != log.header.size()) {
      throw InputError(label, "line " + std::to_string(line_number), std::string(line),
                       std::to_string(log.header.size()) + " comma-separated fields, as the header",
                       line_number);
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::string field(fields[index[c]]);
      char* stop = nullptr;
      errno = 0;
      const double v = std::strtod(field.c_str(), &stop);
      if (field.empty() || stop != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(v)) {
        throw InputError(label, "line " + std::to_string(line_number) + ", column '" + columns[c] + "'",
                         field, "a finite number", line_number);
      }
      values[c].push_back(v);
    }
  }
  if (!have_header) throw InputError(label, "", "", "a header line naming the columns, then samples");
  if (values.empty() || values[0].size() < 8) {
    throw InputError(label, "", std::to_string(values.empty() ? 0 : values[0].size()) + " samples",
                     "at least 8 samples");
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    log.columns[columns[c]] = Eigen::Map<const Eigen::VectorXd>(values[c].data(), static_cast<Eigen::Index>(values[c].size()));
  }
  return log;
}

TimeLog ReadTimeLog(const std::string& path, const std::vector<std::string>& columns,
                    const std::string& config_file, const std::string& config_key) {
  return ParseTimeLog(ReadInputFile(path, InputFileKind::kCsv), path, columns, config_file, config_key);
}

}  // namespace frlq::frf
