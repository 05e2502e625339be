# frlq::export: a tuned or evaluated design as code for a servo card (C99 in double, float and
# fixed point; difference-equation coefficients; Octave and python-control scripts) and the
# coefficient-quantization analysis. Sources are globbed (CONFIGURE_DEPENDS).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(sources)
  frlq_add_library(export SOURCES ${sources} PUBLIC_LINKS frlq::tune frlq::pipeline)
endif()
