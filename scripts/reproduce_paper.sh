#!/usr/bin/env bash
# Reproduces Lee & Rutherford (1999) Table 2 / Figs. 8, 10, 11 into results/paper_reproduction/
# (metrics.json, metrics.csv, designs.csv, step_responses.csv, fig10_feedback_disturbance.csv,
# NOTE.md written by the program from the numbers).
#   scripts/reproduce_paper.sh [extra frlq evaluate arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
if [[ ! -x "$BUILD_DIR/src/cli/frlq" ]]; then
  FRLQ_BUILD_DIR="$BUILD_DIR" scripts/build.sh
fi
status=0
"$BUILD_DIR/src/cli/frlq" evaluate configs/paper_table2.yaml --designs configs/paper_designs.csv "$@" \
  || status=$?
# 0: evaluated; 1: a synthesis failed or a loop is unstable (see metrics.json); 2: bad input.
if [[ $status -eq 2 ]]; then exit 2; fi
cat results/paper_reproduction/NOTE.md
exit $status
