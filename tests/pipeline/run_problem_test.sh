#!/usr/bin/env bash
# End-to-end main job of one shipped problem: `frlq run problems/NAME` with its shipped run
# config, every result redirected to a temporary folder (the configs are copied there with
# results/ and configs/ paths rewritten), so the source tree is not written.
# Passes when the run exits 0 (fit converged, every tuned design meets the spec) and wrote its
# report. Usage: run_problem_test.sh FRLQ SOURCE_DIR PROBLEM_NAME
set -euo pipefail
frlq="${1:?usage: $0 FRLQ SOURCE_DIR PROBLEM_NAME}"
source_dir="${2:?}"
name="${3:?}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$source_dir"
run_config="configs/run_${name}.yaml"
mkdir -p "$work/configs"
rewrite() { sed -e "s|results/|$work/results/|g" -e "s|configs/|$work/configs/|g" "$1"; }
rewrite "$run_config" > "$work/configs/run_${name}.yaml"
for referenced in $(grep -oE 'configs/[A-Za-z0-9_.-]+\.yaml' "$run_config" | sort -u); do
  rewrite "$referenced" > "$work/$referenced"
done
status=0
"$frlq" run "problems/$name" --config "$work/configs/run_${name}.yaml" > "$work/stdout.txt" || status=$?
cat "$work/stdout.txt"
if [ "$status" -ne 0 ]; then
  echo "FAIL: frlq run problems/$name exited $status"
  exit 1
fi
report="$(grep -oE '[^ ]*report\.html' "$work/stdout.txt" | tail -1)"
if [ -z "$report" ] || [ ! -s "$report" ]; then
  echo "FAIL: no report written (stdout names '$report')"
  exit 1
fi
echo "PASS: problems/$name identify -> tune -> report, spec met"
