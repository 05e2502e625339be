# frlq::pipeline: the main job (identify -> tune -> evaluate) and its spec-compliance report.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(sources)
  frlq_add_library(pipeline SOURCES ${sources}
                   PUBLIC_LINKS frlq::tune frlq::identify frlq::report)
endif()
