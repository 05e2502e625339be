// Errors of the operating system while reading or writing files (disk full, permission denied,
// read-only file system, a path component that is a file).
//
// An IoError is an InputError, so the command-line program reports it like bad input (exit
// status 2, "frlq: error: ..."): the fix is on the user's side (free space, permissions, another
// path). Its message names the operation, the path and the OS reason (strerror), e.g.
//   "cannot write results/tune/history.csv: No space left on device (errno 28)".
#pragma once

#include <string>

#include "core/input_error.h"

namespace frlq {

class IoError : public InputError {
 public:
  /// @param operation  "write", "create the folder", "rename ... to", ...
  /// @param path       the file or folder concerned.
  /// @param error_number the errno value of the failed call.
  IoError(const std::string& operation, const std::string& path, int error_number);

  const char* what() const noexcept override { return message_.c_str(); }
  int error_number() const { return error_number_; }

 private:
  std::string message_;
  int error_number_;
};

}  // namespace frlq
