# The bad-input corpus (issue 15): bad_input_cases.py lists the cases, bad_input_corpus.py runs
# each on a temporary copy of configs/, problems/ and results/ and checks exit status, message,
# and that no previous result changed. Python 3 only (no packages).
if(TARGET frlq)
  find_program(FRLQ_PYTHON3 python3)
  if(FRLQ_PYTHON3)
    add_test(NAME cli_bad_input_corpus
             COMMAND ${FRLQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_corpus.py
                     $<TARGET_FILE:frlq> --source ${PROJECT_SOURCE_DIR} --jobs 3 --timeout 15
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli_bad_input_corpus PROPERTIES TIMEOUT 300 LABELS "cli")
  endif()
  # frlq init, frlq model on a bare model file, --example-config of every command.
  add_test(NAME cli_new_plant_commands
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/new_plant_commands_test.sh
                   $<TARGET_FILE:frlq> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_new_plant_commands PROPERTIES TIMEOUT 120 LABELS "cli")
  # The progress line helper of the commands (src/cli/progress_line.h; the CLI has no library).
  frlq_add_test(cli_progress_line_test
                SOURCES progress_line_test.cc ${PROJECT_SOURCE_DIR}/src/cli/progress_line.cc
                LINKS frlq::core)
  target_include_directories(cli_progress_line_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # Progress lines and --quiet on every command (issue 13 item 6): quiet stderr empty, a stage
  # named without it, same results either way, '\r' redraws on a terminal.
  if(FRLQ_PYTHON3)
    add_test(NAME cli_progress_quiet
             COMMAND ${FRLQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/progress_quiet_test.py
                     $<TARGET_FILE:frlq> ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli_progress_quiet PROPERTIES TIMEOUT 180 LABELS "cli")
  endif()
endif()
