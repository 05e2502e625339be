#include "core/input_error.h"

#include <sstream>

namespace frlq {
std::string QuoteExcerpt(const std::string& text, std::size_t max_characters) {
  std::string out;
  std::size_t characters = 0;
  for (std::size_t i = 0; i < text.size();) {
    if (characters == max_characters) {
      out += "\u2026";  // "…"
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (text.compare(i, 3, "\xEF\xBB\xBF") == 0) {
      out += "<BOM>";
      i += 3;
    } else if (c < 0x20 || c == 0x7F) {
      static const char* kHex = "0123456789ABCDEF";
      out += c == '\n' ? std::string("\\n") : c == '\r' ? std::string("\\r")
             : c == '\t' ? std::string("\\t")
             : std::string("\\x") + kHex[c >> 4] + kHex[c & 15];
      ++i;
    } else {
      // Copy one UTF-8 sequence whole (lead byte and its continuation bytes).
      std::size_t length = 1;
      while (i + length < text.size() &&
             (static_cast<unsigned char>(text[i + length]) & 0xC0) == 0x80 && c >= 0xC0) {
        ++length;
      }
      out.append(text, i, length);
      i += length;
    }
    ++characters;
  }
  return out;
}

namespace {
std::string Compose(const std::string& file, const std::string& location, const std::string& value,
                    const std::string& expected, int line) {
  std::ostringstream out;
  out << (file.empty() ? std::string("<input>") : file);
  if (line > 0) out << ":" << line;
  out << ": ";
  if (!location.empty()) out << "'" << QuoteExcerpt(location, 2 * kMaxQuotedCharacters) << "'";
  if (!value.empty()) {
    out << (location.empty() ? "value '" : " = '") << QuoteExcerpt(value) << "'";
  } else if (!location.empty()) {
    out << " is missing or empty";
  }
  // "file: expected a YAML file (no such file)", not "file: : expected ..." when the file
  // itself is the problem.
  out << (location.empty() && value.empty() ? "expected " : ": expected ") << expected;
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
