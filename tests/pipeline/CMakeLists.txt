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
endif()
