# One test executable per <file>_test.cc, linked to frlq::pipeline, plus the browser check of a
# real spec-compliance report (label "browser").
if(TARGET frlq::pipeline)
  frlq_add_area_tests(pipeline)

  add_executable(frlq_spec_report_sample spec_report_sample.cc)
  target_link_libraries(frlq_spec_report_sample PRIVATE frlq::pipeline)
  frlq_set_warnings(frlq_spec_report_sample)
  set(sample_html ${CMAKE_CURRENT_BINARY_DIR}/spec_report_sample.html)
  add_test(NAME pipeline_spec_report_write COMMAND frlq_spec_report_sample ${sample_html}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(pipeline_spec_report_write PROPERTIES FIXTURES_SETUP spec_report_html)
  add_test(NAME pipeline_spec_report_browser_check
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_report_in_browser.py
                   ${sample_html})
  set_tests_properties(pipeline_spec_report_browser_check PROPERTIES
    FIXTURES_REQUIRED spec_report_html LABELS browser TIMEOUT 600)

  # The main job end to end on the second shipped problem (small budgets: the fast CI job of
  # the same code that runs problems/iibm_axis1).
  if(TARGET frlq)
    add_test(NAME pipeline_run_two_mass_belt
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_problem_test.sh $<TARGET_FILE:frlq>
                     ${PROJECT_SOURCE_DIR} two_mass_belt)
    set_tests_properties(pipeline_run_two_mass_belt PROPERTIES TIMEOUT 600 LABELS end_to_end)
  endif()
endif()
