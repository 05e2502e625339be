#!/usr/bin/env bash
# Set-up (with test tools), build, then the whole CTest suite; with FRLQ_SANITIZERS=1 also the
# same suite again in the sanitizer build (build-asan: clang, AddressSanitizer +
# UndefinedBehaviorSanitizer including float-cast-overflow, every report fatal; see
# scripts/build_asan.sh).
#   FRLQ_SANITIZERS=1 scripts/test.sh   both parts
# CI runs the first part only for now (issue 15 item 6 open). The first complete sanitizer run
# (2026-12-17, at 04b1322: 22 min to build, 10.6 min for 478 tests on two loaded cores) failed 6
# tests, none with a memory or UB report; all six are fixed (b7ccf30, 475c4be) but the fixed
# tree has not yet had a complete sanitizer run, so the stage is not switched on in CI yet.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test
scripts/build.sh
ctest --test-dir build --output-on-failure -j "${FRLQ_JOBS:-2}" --timeout 900

if [[ "${FRLQ_SANITIZERS:-0}" == 1 ]]; then
  scripts/build_asan.sh
  # Left out under the sanitizers, by label:
  #   browser  Chromium loads the HTML reports; no frlq code runs there (the C++ that writes the
  #            reports runs under the sanitizers in the report_* and pipeline_* tests).
  #   package  builds outside consumer projects against the installed libraries with the system
  #            compiler and no sanitizer flags, which cannot link ASan-instrumented archives.
  # Leak suppressions: only Open MPI's own allocations (tests/sanitizers/lsan.supp).
  ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1" \
  LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir build-asan --output-on-failure -j "${FRLQ_JOBS:-2}" --timeout 1800 \
      -LE '^(browser|package)$'
fi
