// Errors in user input (problem descriptions, configs, data files).
//
// Every input error names the file, the key (or line), the offending value and what was expected,
// so that an engineer can fix the input without reading code. The command-line program maps
// InputError to exit status 2 (see src/cli/main.cc).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace frlq {

class InputError : public std::runtime_error {
 public:
  /// @param file     path of the offending file ("" when the input is not from a file).
  /// @param location key path ("model.masses[2].mass_kg") or "line 17"; may be empty.
  /// @param value    the offending value as text; may be empty when a key is missing. The message
  ///                 quotes QuoteExcerpt(value) (value() keeps the whole text).
  /// @param expected what was expected ("a positive number", "one of: hz, rad_s").
  /// @param line     1-based line number in the file, or -1 when unknown.
  InputError(std::string file, std::string location, std::string value, std::string expected,
             int line = -1);

  const std::string& file() const { return file_; }
  const std::string& location() const { return location_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }
  int line() const { return line_; }

 private:
  std::string file_, location_, value_, expected_;
  int line_;
};

/// Characters of a value quoted in an InputError message; longer values are cut there and end in
/// "…" (a 200 MB value echoed back helps nobody).
inline constexpr std::size_t kMaxQuotedCharacters = 60;

/// `text` for quoting in a message: at most `max_characters` UTF-8 characters followed by "…"
/// when cut; control bytes as escapes (\n, \r, \t, \xNN) and a UTF-8 byte-order mark as
/// "<BOM>", so that no invisible character hides in a message.
std::string QuoteExcerpt(const std::string& text, std::size_t max_characters = kMaxQuotedCharacters);

/// Thrown for internal contract violations (programming errors), never for bad user input.
/// Unlike assert(), it does not vanish in release builds.
class ContractError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Throws ContractError with `message` when `condition` is false.
inline void Require(bool condition, const std::string& message) {
  if (!condition) throw ContractError(message);
}

}  // namespace frlq
