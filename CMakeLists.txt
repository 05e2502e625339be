cmake_minimum_required(VERSION 3.22)
project(frlq VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Optimization-based design and tuning of frequency-reshaped LQ controllers")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FRLQ_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FRLQ_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(FRLQ_WITH_MPI "Build MPI batch support when OpenMPI is found" ON)
option(FRLQ_NATIVE "Compile for the vector units of the building machine (-march=native: AVX2/FMA \
or AVX-512 kernels in the tuning inner loop); OFF for binaries that must run on other CPUs" ON)
if(FRLQ_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native FRLQ_COMPILER_HAS_MARCH_NATIVE)
  if(FRLQ_COMPILER_HAS_MARCH_NATIVE)
    # For every target alike: Eigen's fixed-size types change alignment with the vector ISA, so
    # mixing objects built with and without it would break their layout.
    add_compile_options(-march=native)
  endif()
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FrlqHelpers)

# ---- Dependencies (all from Debian packages; scripts/setup.sh installs them) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Threads REQUIRED)
if(FRLQ_WITH_MPI)
  # The project enables only CXX; the CXX component provides the C API (the deprecated C++
  # bindings are skipped).
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()
if(FRLQ_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(FRLQ_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# yaml-cpp 0.7 on Debian 12 exports the plain target name `yaml-cpp`.
if(TARGET yaml-cpp AND NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)
endif()

message(STATUS "frlq ${PROJECT_VERSION}: Eigen ${Eigen3_VERSION}, NLopt ${NLopt_VERSION}, "
               "Ceres ${Ceres_VERSION}, Ipopt ${IPOPT_VERSION}, yaml-cpp ${yaml-cpp_VERSION}")
message(STATUS "frlq optional parts: tests=${FRLQ_BUILD_TESTS} benchmarks=${FRLQ_BUILD_BENCHMARKS} "
               "MPI=${MPI_CXX_FOUND}")

add_subdirectory(src)
if(FRLQ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FRLQ_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
# Optional Python module (python/CMakeLists.txt prints whether it is built and why not).
add_subdirectory(python)

# ---- Install / export so that others can find_package(frlq [COMPONENTS ...]) ----
# Every area installed its own export file (frlq_add_library); the package config loads the
# requested components and their dependencies only.
include(CMakePackageConfigHelpers)
get_property(FRLQ_INSTALLED_COMPONENTS GLOBAL PROPERTY FRLQ_AREAS)
if(FRLQ_WITH_MPI AND MPI_CXX_FOUND)
  set(FRLQ_BATCH_WITH_MPI TRUE)
else()
  set(FRLQ_BATCH_WITH_MPI FALSE)
endif()
configure_package_config_file(cmake/frlqConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/frlqConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/frlq)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/frlqConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/frlqConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/frlqConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/frlq)
message(STATUS "frlq package components: ${FRLQ_INSTALLED_COMPONENTS} (batch MPI: ${FRLQ_BATCH_WITH_MPI})")
