#include "report/table.h"

namespace frlq::report {

bool Table::IsValid(std::string* error) const {
  if (headers.empty()) return true;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != headers.size()) {
      if (error != nullptr) {
        *error = "table '" + title + "': row " + std::to_string(r) + " has " +
                 std::to_string(rows[r].size()) + " cells but there are " +
                 std::to_string(headers.size()) + " column headers";
      }
      return false;
    }
  }
  return true;
}

}  // namespace frlq::report
