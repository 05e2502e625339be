# One test executable per <file>_test.cc, linked to frlq::frf.
if(TARGET frlq::frf)
  frlq_add_area_tests(frf)
endif()
