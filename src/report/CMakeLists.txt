# frlq::report. Sources are globbed so that several people can add files to the area at once;
# CONFIGURE_DEPENDS re-runs the glob on every build.
#
# Chart.js (Debian package libjs-chart.js) is embedded into the library at build time so that the
# HTML reports are self-contained: EmbedChartJs.cmake turns chart.min.js into a generated .cc.
set(FRLQ_CHART_JS_PATH "/usr/share/javascript/chart.js/chart.min.js" CACHE FILEPATH
    "Chart.js 3.x UMD build (chart.min.js) inlined into HTML reports")
if(NOT EXISTS "${FRLQ_CHART_JS_PATH}")
  message(FATAL_ERROR
    "frlq::report needs Chart.js at ${FRLQ_CHART_JS_PATH} (FRLQ_CHART_JS_PATH) to embed it into "
    "self-contained HTML reports. Install the Debian package libjs-chart.js "
    "(apt-get install libjs-chart.js; scripts/setup.sh does this) or point FRLQ_CHART_JS_PATH "
    "at a chart.min.js of Chart.js 3.x.")
endif()
set(chart_js_cc ${CMAKE_CURRENT_BINARY_DIR}/generated/chart_js_script.cc)
add_custom_command(
  OUTPUT ${chart_js_cc}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${FRLQ_CHART_JS_PATH} -DOUTPUT=${chart_js_cc}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedChartJs.cmake
  DEPENDS ${FRLQ_CHART_JS_PATH} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedChartJs.cmake
  COMMENT "Embedding Chart.js from ${FRLQ_CHART_JS_PATH} into frlq::report"
  VERBATIM)

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(sources)
  frlq_add_library(report SOURCES ${sources} ${chart_js_cc} PUBLIC_LINKS frlq::core)
endif()
