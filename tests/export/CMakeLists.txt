# One test executable per <file>_test.cc, linked to frlq::export. The generated C is compiled
# with the system C compiler (CMAKE_C_COMPILER when the project enables C, else `cc`).
if(TARGET frlq::export)
  frlq_add_area_tests(export)
endif()
