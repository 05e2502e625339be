# One test executable per <file>_test.cc, linked to frlq::frf.
if(TARGET frlq::frf)
  frlq_add_area_tests(frf)
endif()
# The chain test also fits the estimated FRF (frlq::identify).
if(TARGET frf_identification_from_frf_test AND TARGET frlq::identify)
  target_link_libraries(frf_identification_from_frf_test PRIVATE frlq::identify)
endif()
