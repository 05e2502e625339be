#include "report/html_text.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "core/input_error.h"

namespace frlq::report {

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

std::string NonFiniteText(double value) {
  if (std::isnan(value)) return "NaN";
  return value > 0 ? "inf" : "-inf";
}

}  // namespace

std::string FormatRoundTrip(double value) {
  if (!std::isfinite(value)) return NonFiniteText(value);
  // Shortest representation that reads back to the same double (C++17 to_chars guarantee): this
  // is both exact and compact, e.g. 0.1 stays "0.1" instead of "0.10000000000000001".
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  Require(result.ec == std::errc(), "FormatRoundTrip: to_chars failed");
  return std::string(buffer, result.ptr);
}

std::string FormatSignificant(double value, int significant_digits) {
  Require(significant_digits >= 1 && significant_digits <= 17,
          "FormatSignificant: significant_digits must be in 1..17, got " +
              std::to_string(significant_digits));
  if (!std::isfinite(value)) return NonFiniteText(value);
  char buffer[64];
  // chars_format::general behaves like printf("%.*g"): trailing zeros dropped, exponent form for
  // very large or small magnitudes.
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                    std::chars_format::general, significant_digits);
  Require(result.ec == std::errc(), "FormatSignificant: to_chars failed");
  return std::string(buffer, result.ptr);
}

std::string JsonNumber(double value) {
  // JSON (RFC 8259) has no NaN or Infinity; Chart.js treats null as a missing point (a gap).
  if (!std::isfinite(value)) return "null";
  return FormatRoundTrip(value);
}

std::string JsonString(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      // Inside <script>, "</script>" or "<!--" in a string would end or confuse the element;
      // \u escapes mean the same characters to the JSON/JS parser.
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        if (u < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", u);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

}  // namespace frlq::report
