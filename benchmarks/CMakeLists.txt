# Google Benchmark targets: one executable per <area>_benchmark.cc, linked to frlq::<area> (the
# file-name prefix before "_benchmark"). Build in Release:
#   cmake -S . -B build-release -DCMAKE_BUILD_TYPE=Release && cmake --build build-release --target linear_benchmark
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_benchmark$" "" area ${name})
  if(TARGET frlq::${area})
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE frlq::${area} benchmark::benchmark)
    frlq_set_warnings(${name})
  else()
    message(STATUS "benchmarks: skipping ${name} (no target frlq::${area})")
  endif()
endforeach()
