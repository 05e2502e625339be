# Fuzz targets of every frlq loader (see fuzz_harness.h for the contract they check).
#
# Always: <target>_replay (the target + replay_main.cc) and a CTest test fuzz_<target> that
# replays the shipped seed files and the regression corpus tests/data/fuzz_regressions/<target>/.
# With -DFRLQ_BUILD_FUZZERS=ON (clang only; scripts/fuzz.sh configures build-fuzz with it and
# with -fsanitize=fuzzer-no-link,address,undefined for the libraries): <target>_fuzzer, the
# libFuzzer executable.
#
# Each entry: "<target>|<seed glob>,<seed glob>...": the seed files (globs relative to the source
# tree) are the shipped inputs; scripts/fuzz.sh reads this list to seed its working corpus.
set(frlq_fuzz_targets
  "tune_config|configs/tune_*.yaml,configs/bench_tune_*.yaml"
  "identify_config|configs/identify_*.yaml"
  "evaluate_config|configs/paper_table2.yaml"
  "run_config|configs/run_*.yaml"
  "batch_file|configs/batch_*.yaml"
  "model|problems/*/model*.yaml"
  "design_model|problems/*/design_model.yaml"
  "spec|problems/*/spec.yaml"
  "frf_csv|problems/*/data/*.csv"
  "designs_csv|configs/*.csv"
  "parameter_overrides|problems/*/data/*_parameters.yaml,results/identify_*/calibrated_parameters.yaml"
  "excite_config|configs/excite_*.yaml"
  "frf_config|configs/frf_*.yaml"
  "time_log|tests/data/fuzz_seeds/time_log/*.csv"
  "controller_json|results/*/controller.json")

option(FRLQ_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
if(FRLQ_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FRLQ_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

# The library each target needs (its dependencies come with it); the evaluate loaders live in
# src/cli/evaluate_command.cc, which needs every area.
set(frlq_fuzz_cli_links CLI11::CLI11)
foreach(area core linear model control tune identify report pipeline batch)
  if(TARGET frlq::${area})
    list(APPEND frlq_fuzz_cli_links frlq::${area})
  endif()
endforeach()
function(frlq_fuzz_links name out)
  if(name MATCHES "^(evaluate_config|designs_csv)$")
    set(${out} ${frlq_fuzz_cli_links} PARENT_SCOPE)
  elseif(name STREQUAL "tune_config")
    set(${out} frlq::tune PARENT_SCOPE)
  elseif(name MATCHES "^(excite_config|frf_config|time_log)$")
    set(${out} frlq::frf PARENT_SCOPE)
  elseif(name STREQUAL "controller_json")
    set(${out} frlq::export PARENT_SCOPE)
  elseif(name MATCHES "^(identify_config|frf_csv)$")
    set(${out} frlq::identify PARENT_SCOPE)
  elseif(name STREQUAL "run_config")
    set(${out} frlq::pipeline PARENT_SCOPE)
  elseif(name STREQUAL "batch_file")
    set(${out} frlq::batch PARENT_SCOPE)
  else()
    set(${out} frlq::model PARENT_SCOPE)
  endif()
endfunction()

set(regressions ${PROJECT_SOURCE_DIR}/tests/data/fuzz_regressions)
foreach(entry ${frlq_fuzz_targets})
  string(REPLACE "|" ";" parts "${entry}")
  list(POP_FRONT parts name)
  string(REPLACE "," ";" seed_globs "${parts}")
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzzer.cc)
  if(name STREQUAL "batch_file" AND NOT TARGET frlq::batch)
    continue()
  endif()
  if(name STREQUAL "controller_json" AND NOT TARGET frlq::export)
    continue()
  endif()

  frlq_fuzz_links(${name} links)
  add_executable(fuzz_${name}_replay ${source} replay_main.cc)
  target_link_libraries(fuzz_${name}_replay PRIVATE ${links})
  target_compile_definitions(fuzz_${name}_replay PRIVATE FRLQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  frlq_set_warnings(fuzz_${name}_replay)

  set(seeds "")
  foreach(glob ${seed_globs})
    file(GLOB matched CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${glob})
    list(APPEND seeds ${matched})
  endforeach()
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name}_replay ${regressions}/${name} ${seeds}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS "fuzz" TIMEOUT 120)

  if(FRLQ_BUILD_FUZZERS)
    add_executable(${name}_fuzzer ${source})
    target_link_libraries(${name}_fuzzer PRIVATE ${links})
    target_compile_definitions(${name}_fuzzer PRIVATE FRLQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    frlq_set_warnings(${name}_fuzzer)
  endif()
endforeach()
