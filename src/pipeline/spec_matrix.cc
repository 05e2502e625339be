#include "pipeline/spec_matrix.h"

#include <cmath>

#include "report/html_text.h"

namespace frlq {
namespace {

using nlohmann::json;
using report::TableCell;

std::string Number(double value, int digits = 4) {
  return report::FormatSignificant(value, digits);
}

// A number at a JSON pointer, NaN when absent or null.
double NumberAt(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!j.contains(p) || !j.at(p).is_number()) return std::nan("");
  return j.at(p).get<double>();
}

std::optional<bool> BoolAt(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!j.contains(p) || !j.at(p).is_boolean()) return std::nullopt;
  return j.at(p).get<bool>();
}

struct Item {
  std::string verdict_pointer;  // spec_check flag; empty: informative only
  double value = std::nan("");  // in display units
  std::string unit;
  std::optional<double> limit;  // display units
  bool upper_limit = true;
  std::string missing;          // value text when the value is NaN
};

TableCell VerdictCell(const json& evaluation, const Item& item, bool spec_known) {
  const std::string value_text =
      std::isfinite(item.value) ? Number(item.value) + " " + item.unit : item.missing;
  const std::optional<bool> verdict =
      item.verdict_pointer.empty() ? std::nullopt : BoolAt(evaluation, item.verdict_pointer);
  std::string hover = "value " + value_text;
  if (item.limit) {
    hover += "; limit " + std::string(item.upper_limit ? "<= " : ">= ") + Number(*item.limit) +
             " " + item.unit;
    if (std::isfinite(item.value)) {
      const double margin = item.upper_limit ? *item.limit - item.value : item.value - *item.limit;
      hover += "; margin " + std::string(margin >= 0.0 ? "+" : "") + Number(margin) + " " +
               item.unit + " (positive is inside)";
    }
  } else if (!item.verdict_pointer.empty()) {
    hover += spec_known ? "; the spec sets no limit" : "; limit unknown (spec not loaded)";
  }
  if (!verdict || (!item.limit && spec_known)) {
    return TableCell::Info(value_text).WithHover(hover);
  }
  // Compact: the badge's colour and mark carry the verdict, the value stands beside it; the
  // hover text spells the verdict out.
  hover = std::string(*verdict ? "pass" : "fail") + ": " + hover;
  return (*verdict ? TableCell::Pass("✓ " + value_text) : TableCell::Fail("✗ " + value_text))
      .WithHover(hover);
}

}  // namespace

std::vector<std::string> SpecMatrixItems() {
  return {"settling time",  "overshoot",   "steady-state error", "peak command",
          "phase margin",   "gain margin", "disk margin",        "feedback disturbance"};
}

report::Table SpecMatrix(const std::vector<SpecMatrixRow>& rows, const std::optional<Spec>& spec,
                         const std::string& title) {
  report::Table table;
  table.title = title;
  table.headers = {"design", "overall"};
  for (const std::string& item : SpecMatrixItems()) table.headers.push_back(item);
  for (const SpecMatrixRow& row : rows) {
    const json& e = row.evaluation;
    std::vector<TableCell> cells{row.label};
    const std::string status = e.value("status", std::string("unknown"));
    const std::string message = e.value("message", std::string());
    const std::optional<bool> met = BoolAt(e, "/spec_met");
    if (!e.contains("step") || !e.contains("spec_check")) {
      cells.push_back(TableCell::Fail(status).WithHover(message));
      while (cells.size() < table.headers.size()) cells.push_back("-");
      table.rows.push_back(std::move(cells));
      continue;
    }
    cells.push_back((met.value_or(false) ? TableCell::Pass() : TableCell::Fail())
                        .WithHover(status + ": " + message));
    const bool known = spec.has_value();
    Item settling{"/spec_check/settled_in_time", NumberAt(e, "/step/settling_time_absolute_s"), "s",
                  known ? std::optional<double>(spec->settling_time_s) : std::nullopt, true,
                  "not settled"};
    Item overshoot{"/spec_check/overshoot_ok", 100.0 * NumberAt(e, "/step/overshoot_fraction"), "%",
                   known ? std::optional<double>(100.0 * spec->overshoot_fraction_max)
                         : std::nullopt,
                   true, "n/a"};
    Item error{"/spec_check/steady_state_ok", 1e3 * NumberAt(e, "/step/steady_state_error_m"), "mm",
               known ? std::optional<double>(1e3 * spec->steady_state_error_max_m) : std::nullopt,
               true, "n/a"};
    Item command{"/spec_check/command_limit_ok", NumberAt(e, "/step/peak_command_v"), "V",
                 known ? spec->command_limit_v : std::nullopt, true, "n/a"};
    Item phase{"/spec_check/phase_margin_ok", NumberAt(e, "/margins/phase_margin_deg"), "deg",
               known ? spec->phase_margin_deg_min : std::nullopt, false, "not computed"};
    // A null gain margin with margins present: no phase crossover, the gain margin is infinite.
    Item gain{"/spec_check/gain_margin_ok", NumberAt(e, "/margins/gain_margin_db"), "dB",
              known ? spec->gain_margin_db_min : std::nullopt, false,
              e.contains("margins") ? "infinite" : "not computed"};
    cells.push_back(VerdictCell(e, settling, known));
    cells.push_back(VerdictCell(e, overshoot, known));
    cells.push_back(VerdictCell(e, error, known));
    cells.push_back(VerdictCell(e, command, known));
    cells.push_back(VerdictCell(e, phase, known));
    cells.push_back(VerdictCell(e, gain, known));
    const double disk = NumberAt(e, "/margins/disk_margin");
    cells.push_back(std::isfinite(disk)
                        ? TableCell::Info(Number(disk, 3))
                              .WithHover("symmetric disk margin; phase ±" +
                                         Number(NumberAt(e, "/margins/disk_phase_deg"), 3) +
                                         " deg")
                        : TableCell("-"));
    const double counts = NumberAt(e, "/disturbance/feedback_response_counts");
    cells.push_back(std::isfinite(counts)
                        ? TableCell::Info(Number(counts) + " counts")
                              .WithHover("steady-state amplitude of the performance output for "
                                         "the position-feedback disturbance test: " +
                                         Number(1e3 * NumberAt(e, "/disturbance/feedback_response_m")) +
                                         " mm")
                        : TableCell("-"));
    table.rows.push_back(std::move(cells));
  }
  return table;
}

}  // namespace frlq
