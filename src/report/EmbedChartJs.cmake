# Run at build time (cmake -P) by src/report/CMakeLists.txt: turns chart.min.js into a C++
# source holding the script as a char array (no string literal, so no compiler literal-length
# limit applies), plus its version read from the "Chart.js vX.Y.Z" banner.
# Inputs: INPUT (path of chart.min.js), OUTPUT (generated .cc).
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR byte_count "${hex_length} / 2")
if(byte_count EQUAL 0)
  message(FATAL_ERROR "Chart.js file ${INPUT} is empty; reinstall the Debian package libjs-chart.js")
endif()
# 0x.. per byte, 32 bytes a line.
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
file(READ "${INPUT}" banner LIMIT 200)
if(banner MATCHES "Chart\\.js v([0-9]+\\.[0-9]+\\.[0-9]+)")
  set(version "${CMAKE_MATCH_1}")
else()
  set(version "unknown")
endif()
file(WRITE "${OUTPUT}.tmp"
"// Generated from ${INPUT} by src/report/EmbedChartJs.cmake; do not edit.
#include <cstddef>
#include <string>

#include \"report/chart_js_script.h\"

namespace frlq::report {
namespace {
constexpr unsigned char kChartJsBytes[] = {
${bytes}};
constexpr std::size_t kChartJsByteCount = ${byte_count};
static_assert(sizeof(kChartJsBytes) == kChartJsByteCount);
}  // namespace

const std::string& ChartJsScript() {
  static const std::string script(reinterpret_cast<const char*>(kChartJsBytes),
                                  kChartJsByteCount);
  return script;
}

const char* ChartJsVersion() { return \"${version}\"; }

}  // namespace frlq::report
")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
