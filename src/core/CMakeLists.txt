set(build_info_cc ${CMAKE_CURRENT_BINARY_DIR}/build_info.cc)
add_custom_target(frlq_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${build_info_cc}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${PROJECT_SOURCE_DIR}/cmake/GenerateBuildInfo.cmake
  BYPRODUCTS ${build_info_cc}
  COMMENT "Recording git commit in build_info.cc")

frlq_add_library(core
  SOURCES input_error.cc input_file.cc yaml_view.cc result_directory.cc output_lock.cc io_error.cc provenance.cc ${build_info_cc}
  PUBLIC_LINKS Eigen3::Eigen yaml-cpp::yaml-cpp nlohmann_json::nlohmann_json)
add_dependencies(frlq_core frlq_build_info)
