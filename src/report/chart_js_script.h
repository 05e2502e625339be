// The Chart.js library (Debian package libjs-chart.js, /usr/share/javascript/chart.js/
// chart.min.js, v3.9.1, MIT licence), embedded into frlq::report at build time so that reports
// are self-contained HTML files that need no network.
#pragma once

#include <string>

namespace frlq::report {

/// The complete chart.min.js text, with its licence comment (embedded as a char array generated
/// by src/report/EmbedChartJs.cmake, so no string-literal length limit applies). Built once,
/// thread-safe (function-local static).
const std::string& ChartJsScript();

/// Version string of the embedded script ("3.9.1"), read from its banner at configure time.
const char* ChartJsVersion();

}  // namespace frlq::report
