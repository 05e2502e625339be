# One test executable per <file>_test.cc, linked to frlq::identify.
if(TARGET frlq::identify)
  frlq_add_area_tests(identify)
endif()
