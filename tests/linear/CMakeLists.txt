# One test executable per <file>_test.cc, linked to frlq::linear.
if(TARGET frlq::linear)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    frlq_add_test(linear_${name} SOURCES ${source} LINKS frlq::linear)
  endforeach()
endif()
