#!/usr/bin/env bash
# Set-up (with test tools), build, then the whole CTest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test
scripts/build.sh
ctest --test-dir build --output-on-failure -j "${FRLQ_JOBS:-2}" --timeout 900
