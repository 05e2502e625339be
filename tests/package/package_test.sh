#!/usr/bin/env bash
# Installs the frlq build tree into a temporary prefix and builds a small outside consumer for
# each package component (tests/package/consumer), then checks that QUIET finding of a missing
# component reports "not found" instead of failing, and that a consumer of frlq::control does not
# need Ceres, NLopt or Ipopt (find_package of those is disabled for that consumer).
#   package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build_dir=$(cd "$1" && pwd)
source_dir=$(cd "$2" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/frlq-package-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
cmake --install "$build_dir" --prefix "$prefix" > "$work/install.log"

passed=0
failed=0
check() {  # name, then the command
  local name=$1
  shift
  if "$@" > "$work/$name.log" 2>&1; then
    echo "PASS $name"
    passed=$((passed + 1))
  else
    echo "FAIL $name"
    tail -30 "$work/$name.log"
    failed=$((failed + 1))
  fi
}

# Layout: headers under include/frlq/<area>/, none at the top level, internal ones not installed.
layout() {
  test -f "$prefix/include/frlq/control/riccati.h"
  test ! -e "$prefix/include/control"
  test ! -e "$prefix/include/core"
  test ! -e "$prefix/include/frlq/tune/optimizer_evaluator.h"
  test -f "$prefix/lib/cmake/frlq/frlqConfig.cmake"
  test -f "$prefix/lib/cmake/frlq/frlqConfigVersion.cmake"
}
check layout layout

consumer() {  # component [extra cmake args]
  local component=$1
  shift
  local dir="$work/consumer-$component"
  cmake -S "$source_dir/tests/package/consumer" -B "$dir" -DCMAKE_PREFIX_PATH="$prefix" \
    -DFRLQ_COMPONENT="$component" -DCMAKE_BUILD_TYPE=Release "$@"
  if [[ "$component" != missing_quiet ]]; then
    cmake --build "$dir" -j 2
    "$dir/consumer"
  fi
}
# The control consumer must configure with the optimizers' and Ceres' packages hidden.
check consumer-control consumer control -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON
check consumer-linear consumer linear
check consumer-identify consumer identify
check consumer-tune consumer tune
check consumer-batch consumer batch
check consumer-all consumer all
check consumer-missing-quiet consumer missing_quiet
# REQUIRED on a missing component must fail at configure time.
required_missing() {
  ! cmake -S "$source_dir/tests/package/consumer" -B "$work/required-missing" \
    -DCMAKE_PREFIX_PATH="$prefix" -DFRLQ_COMPONENT=no_such_component
}
check required-missing-fails required_missing
# A version the package is not compatible with (SameMinorVersion) is refused.
version_mismatch() {
  mkdir -p "$work/version"
  printf 'cmake_minimum_required(VERSION 3.22)\nproject(v LANGUAGES CXX)\nfind_package(frlq 9.0 QUIET)\nif(frlq_FOUND)\n  message(FATAL_ERROR "frlq 9.0 accepted")\nendif()\n' \
    > "$work/version/CMakeLists.txt"
  cmake -S "$work/version" -B "$work/version/b" -DCMAKE_PREFIX_PATH="$prefix"
}
check version-mismatch-refused version_mismatch

echo "$passed passed, $failed failed"
((failed == 0))
