#!/usr/bin/env bash
# Reproduces Lee & Rutherford (1999) Table 2 / Figs. 8, 10, 11 into results/paper_reproduction/
# (result.json, metrics.csv, step_responses.csv, disturbance_response.csv, and NOTE.md filled by
# the program from result.json with the template problems/iibm_axis1/paper_reproduction_note.md;
# docs/results.md describes the files).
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
# 0: evaluated; 1: a synthesis failed or a loop is unstable (see result.json); 2: bad input.
if [[ $status -eq 2 ]]; then exit 2; fi
cat results/paper_reproduction/NOTE.md
exit $status
