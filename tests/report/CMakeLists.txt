# One test executable per <file>_test.cc, linked to frlq::report.
if(TARGET frlq::report)
  frlq_add_area_tests(report)

  # Headless-browser check (label "browser"): the sample program writes a report with every
  # element plus deliberately broken variants; scripts/check_report_in_browser.py loads each in
  # headless Chromium and requires the good page to draw all charts without errors and each broken
  # page to be caught. Fails (does not skip) when Chromium is missing: scripts/setup.sh --test
  # installs it.
  add_executable(frlq_report_browser_sample report_browser_sample.cc)
  target_link_libraries(frlq_report_browser_sample PRIVATE frlq::report)
  frlq_set_warnings(frlq_report_browser_sample)
  add_test(NAME report_browser_check
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_report_in_browser.py
                   --self-test --sample-program $<TARGET_FILE:frlq_report_browser_sample>
                   --work-dir ${CMAKE_CURRENT_BINARY_DIR}/browser_check)
  set_tests_properties(report_browser_check PROPERTIES LABELS browser TIMEOUT 600)
  # Without Chromium the checker must fail loudly (exit 2, naming the package), never pass.
  add_test(NAME report_browser_check_without_chromium
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_report_in_browser.py
                   --chromium /nonexistent/chromium unused.html)
  set_tests_properties(report_browser_check_without_chromium PROPERTIES LABELS browser TIMEOUT 60
    PASS_REGULAR_EXPRESSION "Install the Debian package 'chromium'.*exit status 2")
endif()
