#!/usr/bin/env bash
# Set-up, build, then the main job on the shipped IIBM problem.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
# Until the full pipeline lands (issue 6) the main job is the model summary.
exec build/src/cli/frlq model problems/iibm_axis1 "$@"
