# frlq_add_library(<area> SOURCES ... [PUBLIC_LINKS ...] [PRIVATE_LINKS ...])
# Defines target frlq_<area> with alias frlq::<area>, warnings on, installed and exported.
function(frlq_add_library area)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(frlq_${area} ${ARG_SOURCES})
  add_library(frlq::${area} ALIAS frlq_${area})
  set_target_properties(frlq_${area} PROPERTIES EXPORT_NAME ${area} OUTPUT_NAME frlq_${area})
  target_include_directories(frlq_${area} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(frlq_${area} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE ${ARG_PRIVATE_LINKS})
  frlq_set_warnings(frlq_${area})
  install(TARGETS frlq_${area} EXPORT frlqTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${area}
          FILES_MATCHING PATTERN "*.h")
endfunction()

function(frlq_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
                         -Wno-deprecated-declarations -Wno-missing-field-initializers)
endfunction()

# frlq_add_test(<name> SOURCES ... [LINKS ...] [LABELS ...] [TIMEOUT seconds])
# One GoogleTest executable registered with CTest; tests run from the source tree root so
# relative paths such as problems/iibm_axis1 resolve. FRLQ_SOURCE_DIR is defined for them.
function(frlq_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LINKS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINKS} frlq::testing GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FRLQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  frlq_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  include(GoogleTest)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

# frlq_add_area_tests(<area>): one GoogleTest executable per tests/<area>/<file>_test.cc, named
# <area>_<file>_test and linked to frlq::<area> (tests mirror sources).
function(frlq_add_area_tests area)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    frlq_add_test(${area}_${name} SOURCES ${source} LINKS frlq::${area})
  endforeach()
endfunction()
