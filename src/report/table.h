// Table description for HTML reports: headers and rows of cells, a cell optionally carrying a
// pass/fail/info status rendered as a coloured badge.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace frlq::report {

/// Status badge of a cell. CSS classes: "status-pass", "status-fail", "status-info" (none: no
/// class, no badge).
enum class CellStatus { kNone, kPass, kFail, kInfo };

struct TableCell {
  std::string text;  ///< HTML-escaped on output
  CellStatus status = CellStatus::kNone;
  /// Tooltip shown on hover (the cell's title attribute), e.g. the value, limit and margin
  /// behind a verdict badge; HTML-escaped; empty: none.
  std::string hover;

  TableCell() = default;
  TableCell(std::string cell_text) : text(std::move(cell_text)) {}  // NOLINT: implicit on purpose
  TableCell(const char* cell_text) : text(cell_text) {}             // NOLINT: implicit on purpose
  TableCell(std::string cell_text, CellStatus cell_status)
      : text(std::move(cell_text)), status(cell_status) {}

  static TableCell Pass(std::string cell_text = "pass") {
    return {std::move(cell_text), CellStatus::kPass};
  }
  static TableCell Fail(std::string cell_text = "fail") {
    return {std::move(cell_text), CellStatus::kFail};
  }
  static TableCell Info(std::string cell_text) { return {std::move(cell_text), CellStatus::kInfo}; }

  /// This cell with `tooltip` as its hover text.
  TableCell WithHover(std::string tooltip) const {
    TableCell cell = *this;
    cell.hover = std::move(tooltip);
    return cell;
  }
};

struct Table {
  std::string title;                         ///< caption; may be empty
  std::vector<std::string> headers;          ///< column headers; may be empty (no header row)
  std::vector<std::vector<TableCell>> rows;  ///< each row has headers.size() cells if headers set

  /// False (naming the row and its size) when headers are given and a row has another size.
  bool IsValid(std::string* error) const;
};

}  // namespace frlq::report
