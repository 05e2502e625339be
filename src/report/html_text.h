// Text and number formatting used by HtmlReport; public so that report builders format table
// numbers the same way and so that escaping is unit-tested.
#pragma once

#include <string>
#include <string_view>

namespace frlq::report {

/// Escapes & < > " ' for use in HTML text and double- or single-quoted attribute values.
std::string EscapeHtml(std::string_view text);

/// Shortest text that parses back to exactly `value` (std::to_chars), e.g. 0.1 -> "0.1",
/// 1e-300 -> "1e-300". NaN -> "NaN", +-inf -> "inf"/"-inf" (for display, not JSON).
std::string FormatRoundTrip(double value);

/// Compact display with `significant_digits` (1..17) significant digits, trailing zeros dropped,
/// e.g. (0.0123456, 3) -> "0.0123", (12345.6, 3) -> "1.23e+04". NaN/inf as FormatRoundTrip.
std::string FormatSignificant(double value, int significant_digits = 4);

/// JSON number: FormatRoundTrip for finite values, "null" for NaN and +-inf (JSON has neither).
std::string JsonNumber(double value);

/// JSON string literal with quotes; escapes " \ control characters, and '<' '>' '&' as \u003c
/// \u003e \u0026 so that the literal is safe inside an HTML <script> element.
std::string JsonString(std::string_view text);

}  // namespace frlq::report
