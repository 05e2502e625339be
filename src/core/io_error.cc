#include "core/io_error.h"

#include <cstring>

namespace frlq {
namespace {
std::string Reason(int error_number) {
  return std::string(std::strerror(error_number)) + " (errno " + std::to_string(error_number) + ")";
}
}  // namespace

IoError::IoError(const std::string& operation, const std::string& path, int error_number)
    : InputError(path, "", "", "a location frlq can " + operation + " (" + Reason(error_number) +
                                   ")"),
      message_("cannot " + operation + " " + path + ": " + Reason(error_number)),
      error_number_(error_number) {}

}  // namespace frlq
