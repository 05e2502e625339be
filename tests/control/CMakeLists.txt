# One test executable per <file>_test.cc, linked to frlq::control.
if(TARGET frlq::control)
  frlq_add_area_tests(control)
endif()
