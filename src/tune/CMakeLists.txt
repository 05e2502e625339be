# frlq::tune. Sources are globbed so that several people can add files to the area at once;
# CONFIGURE_DEPENDS re-runs the glob on every build.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(sources)
  frlq_add_library(tune SOURCES ${sources} PUBLIC_LINKS frlq::control NLopt::nlopt PkgConfig::IPOPT
                   INTERNAL_HEADERS optimizer_evaluator.h)
endif()
