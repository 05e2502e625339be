# Google Benchmark targets: one executable per <area>_benchmark.cc, named after the file and
# linked to frlq::<area>, where <area> is the file-name prefix before "_benchmark" (so
# control_benchmark.cc links frlq::control). When that prefix is not an area, the part before its
# first underscore is tried (control_evaluation_benchmark.cc -> frlq::control). Build in Release:
#   cmake -S . -B build-release -DCMAKE_BUILD_TYPE=Release
#   cmake --build build-release --target linear_benchmark
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_benchmark$" "" area ${name})
  if(NOT TARGET frlq::${area})
    string(REGEX REPLACE "_.*$" "" area ${area})
  endif()
  if(TARGET frlq::${area})
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE frlq::${area} benchmark::benchmark)
    frlq_set_warnings(${name})
  else()
    message(STATUS "benchmarks: skipping ${name} (no library target frlq::${area})")
  endif()
endforeach()
