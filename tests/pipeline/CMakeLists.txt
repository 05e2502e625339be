# One test executable per <file>_test.cc, linked to frlq::pipeline, plus the browser check of a
# real spec-compliance report (label "browser").
if(TARGET frlq::pipeline)
  frlq_add_area_tests(pipeline)

  add_executable(frlq_spec_report_sample spec_report_sample.cc)
  target_link_libraries(frlq_spec_report_sample PRIVATE frlq::pipeline frlq::testing)
  frlq_set_warnings(frlq_spec_report_sample)
  set(sample_html ${CMAKE_CURRENT_BINARY_DIR}/spec_report_sample.html)
  add_test(NAME pipeline_spec_report_write COMMAND frlq_spec_report_sample ${sample_html}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(pipeline_spec_report_write PROPERTIES FIXTURES_SETUP spec_report_html)
  # The sections of issue 13 must be in the page Chromium rendered (chart titles are the
  # canvases' aria-labels).
  add_test(NAME pipeline_spec_report_browser_check
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_report_in_browser.py
                   ${sample_html}
                   --expect-text "Design parameters (physical units)"
                   --expect-text "State-feedback gains"
                   --expect-text "Input weight |W(j2πf)|"
                   --expect-text "Tracking error near the target"
                   --expect-text "settling time"
                   --expect-text "status-pass"
                   --expect-text "status-fail")
  set_tests_properties(pipeline_spec_report_browser_check PROPERTIES
    FIXTURES_REQUIRED spec_report_html LABELS browser TIMEOUT 600)

  # `frlq report` on the committed canonical results (identify, tune with its nonlinear
  # verification, evaluate, batch): the page must render in Chromium with every section.
  if(TARGET frlq)
    set(result_report_dir ${CMAKE_CURRENT_BINARY_DIR}/result_report_sample)
    add_test(NAME pipeline_result_report_write
             COMMAND frlq report results/identify_iibm results/tune_iibm_frlq
                     results/paper_reproduction results/batch_stroke_sweep
                     --output ${result_report_dir}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(pipeline_result_report_write PROPERTIES
      FIXTURES_SETUP result_report_html)
    add_test(NAME pipeline_result_report_browser_check
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_report_in_browser.py
                     ${result_report_dir}/report.html
                     --expect-text "Identified parameters"
                     --expect-text "Identifiability: each direction"
                     --expect-text "Fit residual: magnitude (model - data)"
                     --expect-text "Spec compliance of the tuned design"
                     --expect-text "Design parameters (physical units)"
                     --expect-text "Nonlinear verification"
                     --expect-text "Tracking error on truth"
                     --expect-text "Jobs (results/batch_stroke_sweep/summary.csv)")
    set_tests_properties(pipeline_result_report_browser_check PROPERTIES
      FIXTURES_REQUIRED result_report_html LABELS browser TIMEOUT 600)
  endif()

  # The main job end to end on the second shipped problem (small budgets: the fast CI job of
  # the same code that runs problems/iibm_axis1).
  if(TARGET frlq)
    add_test(NAME pipeline_run_two_mass_belt
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_problem_test.sh $<TARGET_FILE:frlq>
                     ${PROJECT_SOURCE_DIR} two_mass_belt)
    set_tests_properties(pipeline_run_two_mass_belt PROPERTIES TIMEOUT 600 LABELS end_to_end)
    # `frlq evaluate` on 30 random two-mass plants, designs and rates against a closed-loop
    # simulation that shares no code with frlq (plant written from its physics in numpy).
    add_test(NAME pipeline_independent_evaluation_check
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/independent_evaluation_check.py
                     $<TARGET_FILE:frlq> ${CMAKE_CURRENT_BINARY_DIR}/independent_evaluation_check
                     --draws 30 --seed 2)
    set_tests_properties(pipeline_independent_evaluation_check PROPERTIES TIMEOUT 600
                         LABELS end_to_end)
  endif()
endif()
