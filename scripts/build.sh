#!/usr/bin/env bash
# Configures and builds frlq in build/ (Release, two parallel jobs: the machines have two cores).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@" > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; exit 1; }
grep -E '^-- frlq' "$BUILD_DIR.configure.log" || true
cmake --build "$BUILD_DIR" -j "${FRLQ_JOBS:-2}"
