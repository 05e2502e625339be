# Shared test support (common problems, tolerances, golden-data paths).
add_library(frlq_testing INTERFACE)
add_library(frlq::testing ALIAS frlq_testing)
target_include_directories(frlq_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(frlq_testing INTERFACE frlq::core)

foreach(area core linear model control tune identify report pipeline batch cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
