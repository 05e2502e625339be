#!/usr/bin/env bash
# Configures and builds the sanitizer build in build-asan: clang, AddressSanitizer +
# UndefinedBehaviorSanitizer (float-cast-overflow included, every UB report fatal), -O1, line
# tables only. The same build carries libFuzzer's coverage instrumentation
# (-fsanitize=fuzzer-no-link) and builds the fuzz targets (FRLQ_BUILD_FUZZERS), so that
# scripts/test.sh (the CTest suite under the sanitizers) and scripts/fuzz.sh share one build:
# on two cores a second full clang build would cost more than the instrumentation does.
# No Python module here: an ASan-instrumented extension cannot be loaded into the system's
# uninstrumented python3 (the ASan runtime must come first in the process); the C++ it wraps is
# the library's, which the C++ tests exercise under the sanitizers.
#
#   scripts/build_asan.sh [--target T...]   (extra arguments go to cmake --build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_ASAN_BUILD_DIR:-build-asan}"
sanitize="-fsanitize=address,undefined,float-cast-overflow,fuzzer-no-link"
sanitize+=" -fno-sanitize-recover=undefined,float-cast-overflow -fno-omit-frame-pointer"
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD"
  # -g1 makes ccache hash the working directory (debug info names it), so every clean clone
  # would miss the cache; the paths in the debug info matter less here than rebuilding 38
  # CPU-minutes per clone.
  export CCACHE_NOHASHDIR=1
fi
# -Wno-unknown-warning-option: the warning set (cmake/FrlqHelpers.cmake) is GCC's; clang lacks
# -Wshadow=local.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  "${launcher[@]}" -DFRLQ_BUILD_BENCHMARKS=OFF -DFRLQ_BUILD_FUZZERS=ON -DFRLQ_BUILD_PYTHON=OFF \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
  "-DCMAKE_CXX_FLAGS=$sanitize -Wno-unknown-warning-option" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" \
  "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined" > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; exit 1; }
cmake --build "$BUILD_DIR" -j "${FRLQ_JOBS:-2}" "$@"
