# One test executable per <file>_test.cc, linked to frlq::model.
if(TARGET frlq::model)
  frlq_add_area_tests(model)
endif()
