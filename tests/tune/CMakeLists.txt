# One test executable per <file>_test.cc, linked to frlq::tune.
if(TARGET frlq::tune)
  frlq_add_area_tests(tune)
endif()
