# One test executable per <file>_test.cc, linked to frlq::report.
if(TARGET frlq::report)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    frlq_add_test(report_${name} SOURCES ${source} LINKS frlq::report)
  endforeach()
endif()
