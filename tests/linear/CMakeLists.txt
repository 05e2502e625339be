# One test executable per <file>_test.cc, linked to frlq::linear.
if(TARGET frlq::linear)
  frlq_add_area_tests(linear)
endif()
