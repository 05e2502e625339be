#include "core/input_error.h"

#include <sstream>

namespace frlq {
namespace {
std::string Compose(const std::string& file, const std::string& location, const std::string& value,
                    const std::string& expected, int line) {
  std::ostringstream out;
  out << (file.empty() ? std::string("<input>") : file);
  if (line > 0) out << ":" << line;
  out << ": ";
  if (!location.empty()) out << "'" << location << "'";
  if (!value.empty()) {
    out << (location.empty() ? "value '" : " = '") << value << "'";
  } else if (!location.empty()) {
    out << " is missing or empty";
  }
  out << ": expected " << expected;
  return out.str();
}
}  // namespace

InputError::InputError(std::string file, std::string location, std::string value,
                       std::string expected, int line)
    : std::runtime_error(Compose(file, location, value, expected, line)),
      file_(std::move(file)),
      location_(std::move(location)),
      value_(std::move(value)),
      expected_(std::move(expected)),
      line_(line) {}

}  // namespace frlq
