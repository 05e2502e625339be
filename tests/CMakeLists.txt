# Shared test support (common problems, tolerances, golden-data paths).
add_library(frlq_testing INTERFACE)
add_library(frlq::testing ALIAS frlq_testing)
target_include_directories(frlq_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(frlq_testing INTERFACE frlq::core)

foreach(area core linear model control tune identify frf report pipeline export batch cli package fuzz docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The library names no particular problem (issue 11): src/ is grepped for the shipped problem's
# name, its signal names and the paper's figures and numbers.
add_test(NAME source_problem_neutral
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/source/problem_neutral_sources_test.sh
                 ${PROJECT_SOURCE_DIR})

# Committed results name a clean commit of this history (issue 13, item 7): provenance in every
# JSON, marker and report under results/ is a full hash without "+dirty", an ancestor of HEAD.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME source_results_provenance
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/source/results_provenance_test.py
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(source_results_provenance PROPERTIES SKIP_RETURN_CODE 77)
endif()
