# Areas, in dependency order. Each area owns its CMakeLists.txt and defines frlq::<area>.
foreach(area core linear model control tune identify frf report pipeline export batch)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
add_subdirectory(cli)
