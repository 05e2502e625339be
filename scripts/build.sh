#!/usr/bin/env bash
# Configures and builds frlq in build/ (Release, two parallel jobs: the machines have two cores).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
# ccache when the machine has it (a rebuild after a small change, or a second clone, reuses the
# objects of identical sources; CCACHE_BASEDIR makes the paths relative so clones share them).
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD"
fi
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; exit 1; }
grep -E '^-- frlq' "$BUILD_DIR.configure.log" || true
cmake --build "$BUILD_DIR" -j "${FRLQ_JOBS:-2}"
