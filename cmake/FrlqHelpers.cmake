# frlq_add_library(<area> SOURCES ... [PUBLIC_LINKS ...] [PRIVATE_LINKS ...]
#                   [INTERNAL_HEADERS ...])
# Defines target frlq_<area> with alias frlq::<area>, warnings on, installed and exported as the
# package component <area> (its own export file frlq-<area>-targets.cmake, so that a consumer of
# one component needs only that component's dependencies; see cmake/frlqConfig.cmake.in).
# Public headers install under include/frlq/<area>/; INTERNAL_HEADERS (file names relative to the
# area folder) are not installed. Installed consumers may write either
# #include "frlq/control/riccati.h" or, as the sources do, #include "control/riccati.h".
function(frlq_add_library area)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS;INTERNAL_HEADERS" ${ARGN})
  add_library(frlq_${area} ${ARG_SOURCES})
  add_library(frlq::${area} ALIAS frlq_${area})
  set_target_properties(frlq_${area} PROPERTIES EXPORT_NAME ${area} OUTPUT_NAME frlq_${area})
  target_include_directories(frlq_${area} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/frlq>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(frlq_${area} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE ${ARG_PRIVATE_LINKS})
  frlq_set_warnings(frlq_${area})
  if(FRLQ_NATIVE AND FRLQ_COMPILER_HAS_MARCH_NATIVE)
    # Eigen's fixed-size types change alignment with the vector ISA: a consumer compiled without
    # the library's -march=native would see other object layouts (heap corruption). The flag is
    # therefore part of the installed interface; configure with -DFRLQ_NATIVE=OFF for a package
    # that consumers build with their own flags.
    target_compile_options(frlq_${area} INTERFACE $<INSTALL_INTERFACE:-march=native>)
  endif()
  install(TARGETS frlq_${area} EXPORT frlq_${area}_targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT frlq_${area}_targets NAMESPACE frlq:: FILE frlq-${area}-targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/frlq)
  file(GLOB headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  if(ARG_INTERNAL_HEADERS)
    list(REMOVE_ITEM headers ${ARG_INTERNAL_HEADERS})
  endif()
  list(TRANSFORM headers PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/frlq/${area})
  set_property(GLOBAL APPEND PROPERTY FRLQ_AREAS ${area})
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
