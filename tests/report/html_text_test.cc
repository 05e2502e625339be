#include "report/html_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "core/input_error.h"

namespace frlq::report {
namespace {

TEST(EscapeHtmlTest, EscapesTheFiveSpecialCharacters) {
  EXPECT_EQ(EscapeHtml("<a href=\"x\">Tom & 'Jerry'</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;");
}

TEST(EscapeHtmlTest, LeavesOtherTextIncludingUtf8Unchanged) {
  EXPECT_EQ(EscapeHtml("travel \xC2\xB1 3.175 mm, 20 \xC2\xB0"
                       "C"),
            "travel \xC2\xB1 3.175 mm, 20 \xC2\xB0"
            "C");
  EXPECT_EQ(EscapeHtml(""), "");
}

TEST(FormatRoundTripTest, IsCompactForSimpleDecimals) {
  EXPECT_EQ(FormatRoundTrip(0.1), "0.1");
  EXPECT_EQ(FormatRoundTrip(3.175), "3.175");
  EXPECT_EQ(FormatRoundTrip(-2.0), "-2");
  EXPECT_EQ(FormatRoundTrip(1e-300), "1e-300");
}

TEST(FormatRoundTripTest, ParsesBackToTheSameDouble) {
  // Property: strtod(FormatRoundTrip(v)) == v bit for bit, including awkward values.
  const std::vector<double> values = {1.0 / 3.0,
                                      0.1 + 0.2,
                                      2.0 / 7.0 * 1e22,
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::max(),
                                      -std::numeric_limits<double>::min(),
                                      6.02214076e23,
                                      123456789.123456789};
  for (double v : values) {
    const std::string text = FormatRoundTrip(v);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
    EXPECT_LE(text.size(), 24u) << text;  // shortest form: at most 17 digits plus sign/exponent
  }
}

TEST(FormatRoundTripTest, NamesNonFiniteValues) {
  EXPECT_EQ(FormatRoundTrip(std::nan("")), "NaN");
  EXPECT_EQ(FormatRoundTrip(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatRoundTrip(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(FormatSignificantTest, RoundsAndDropsTrailingZeros) {
  EXPECT_EQ(FormatSignificant(0.0123456, 3), "0.0123");
  EXPECT_EQ(FormatSignificant(12345.6, 3), "1.23e+04");
  EXPECT_EQ(FormatSignificant(2.5, 4), "2.5");
  EXPECT_EQ(FormatSignificant(0.2996, 3), "0.3");
  EXPECT_EQ(FormatSignificant(std::nan(""), 3), "NaN");
}

TEST(FormatSignificantTest, RejectsDigitCountsOutsideOneToSeventeen) {
  EXPECT_THROW(FormatSignificant(1.0, 0), ContractError);
  EXPECT_THROW(FormatSignificant(1.0, 18), ContractError);
}

TEST(JsonNumberTest, EmitsNullForNanAndInfinities) {
  // JSON has no NaN/Infinity literals; Chart.js draws null as a gap.
  EXPECT_EQ(JsonNumber(std::nan("")), "null");
  EXPECT_EQ(JsonNumber(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(JsonNumber(-std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(JsonNumber(-1.5), "-1.5");
  EXPECT_EQ(JsonNumber(0.0), "0");
}

TEST(JsonStringTest, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(JsonString("a\"b\\c\nd\te\x01"), "\"a\\\"b\\\\c\\nd\\te\\u0001\"");
}

TEST(JsonStringTest, CannotCloseTheScriptElement) {
  const std::string json = JsonString("</script><!-- & -->");
  EXPECT_EQ(json.find('<'), std::string::npos) << json;
  EXPECT_EQ(json.find('>'), std::string::npos) << json;
  EXPECT_EQ(json.find('&'), std::string::npos) << json;
  EXPECT_EQ(json, "\"\\u003c/script\\u003e\\u003c!-- \\u0026 --\\u003e\"");
}

}  // namespace
}  // namespace frlq::report
