# One test executable per <file>_test.cc, linked to frlq::batch.
if(TARGET frlq::batch)
  frlq_add_area_tests(batch)

  # Test double of the frlq program (see fake_frlq_job.cc) for end-to-end batch runs.
  add_executable(batch_fake_frlq_job fake_frlq_job.cc)
  target_link_libraries(batch_fake_frlq_job PRIVATE frlq::core yaml-cpp::yaml-cpp
                        nlohmann_json::nlohmann_json)
  frlq_set_warnings(batch_fake_frlq_job)

  # End-to-end `frlq batch` runs (shell driver). The frlq program must build for these.
  if(TARGET frlq)
    set(driver ${CMAKE_CURRENT_SOURCE_DIR}/batch_cli_test.sh)
    foreach(scenario bad_file local resume mpi real_evaluate)
      add_test(NAME batch_cli_${scenario}
               COMMAND bash ${driver} ${scenario} $<TARGET_FILE:frlq>
                       $<TARGET_FILE:batch_fake_frlq_job>
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(batch_cli_${scenario} PROPERTIES TIMEOUT 300)
    endforeach()
    set_tests_properties(batch_cli_mpi PROPERTIES LABELS "mpi")
    # Output safety fault tests (issue 15): refusals, concurrent runs, kill -9, disk full.
    set(safety ${CMAKE_CURRENT_SOURCE_DIR}/output_safety_test.sh)
    foreach(scenario refusals concurrent kill_tune kill_batch disk_full all_or_nothing)
      add_test(NAME output_safety_${scenario}
               COMMAND bash ${safety} ${scenario} $<TARGET_FILE:frlq>
                       $<TARGET_FILE:batch_fake_frlq_job>
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(output_safety_${scenario} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
    endforeach()
    set_tests_properties(batch_cli_real_evaluate PROPERTIES LABELS "mpi")
    # Under the sanitizers (scripts/test.sh): Open MPI is built without frame pointers, so
    # LeakSanitizer's fast unwinder stops one frame into its allocations and the suppressions
    # (tests/sanitizers/lsan.supp, by library name) cannot match; the slow unwinder sees the
    # library. Only these tests pay for it. No effect on uninstrumented builds.
    set_tests_properties(batch_cli_mpi batch_cli_real_evaluate PROPERTIES
                         ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::fast_unwind_on_malloc=0")
  endif()
endif()
