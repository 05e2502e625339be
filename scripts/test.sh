#!/usr/bin/env bash
# Set-up (with test tools), build, then the whole CTest suite twice: in the normal build (build:
# GCC, Release) and in the sanitizer build (build-asan: clang, AddressSanitizer +
# UndefinedBehaviorSanitizer including float-cast-overflow, every report fatal, leak checking
# with suppressions only for Open MPI's own allocations; see scripts/build_asan.sh).
#   scripts/test.sh                     both parts (what CI runs, issue 15 item 6)
#   FRLQ_SANITIZERS=0 scripts/test.sh   the normal build only (a quick local check)
# Cost of the sanitizer part on two cores: about 38 CPU-minutes to build from a cold cache
# (ccache makes a rebuild a few minutes) and 10-12 minutes for the suite (726 s at 0c5d2e3).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test
scripts/build.sh
ctest --test-dir build --output-on-failure -j "${FRLQ_JOBS:-2}" --timeout 900

if [[ "${FRLQ_SANITIZERS:-1}" == 1 ]]; then
  scripts/build_asan.sh
  # Left out under the sanitizers, by label:
  #   browser  Chromium loads the HTML reports; no frlq code runs there (the C++ that writes the
  #            reports runs under the sanitizers in the report_* and pipeline_* tests).
  #   package  builds outside consumer projects against the installed libraries with the system
  #            compiler and no sanitizer flags, which cannot link ASan-instrumented archives.
  # And by name, the identification property draws (tests/identify/frequency_fit_property_test.cc:
  # RecoveryTest, WrongModelTest, MissingBeltDamperTest): each case is 20 (the last 40) Ceres
  # fits of the 13-state model, 130-300 s
  # under ASan (measured 2026-12-17; over their 300 s timeout), 8-10 s in the normal build, where
  # they run. The fit code runs sanitized in the other identify tests.
  # Leak suppressions: only Open MPI's own allocations (tests/sanitizers/lsan.supp).
  ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1" \
  LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir build-asan --output-on-failure -j "${FRLQ_JOBS:-2}" --timeout 1800 \
      -LE '^(browser|package)$' -E '(/RecoveryTest|/WrongModelTest|^MissingBeltDamperTest)\.'
fi
