#!/usr/bin/env bash
# Set-up, build, then the main job on the shipped IIBM problem: identify the calibrated model,
# tune FRLQ (first-order and higher-order weights) and PD on it, evaluate the paper's design,
# and write the spec-compliance report (results/run_iibm_axis1/report.html).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
exec build/src/cli/frlq run problems/iibm_axis1 "$@"
