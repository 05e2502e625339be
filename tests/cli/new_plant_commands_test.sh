#!/usr/bin/env bash
# New plants without C++ (issue 11 item 6): `frlq init` writes a starter problem that loads and
# refuses to overwrite; `frlq model` summarizes a bare model file; every command's
# --example-config prints a commented example (that each one loads is checked by
# tests/docs/config_reference_test.cc, which links the same texts).
# Usage: new_plant_commands_test.sh FRLQ SOURCE_DIR
set -uo pipefail
frlq="${1:?usage: $0 FRLQ SOURCE_DIR}"
cd "${2:?}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failures=0
check() {  # check DESCRIPTION EXPECTED_STATUS COMMAND...
  local what="$1" expected="$2"
  shift 2
  "$@" > "$work/out.txt" 2>&1
  local status=$?
  if [ "$status" -ne "$expected" ]; then
    echo "FAIL: $what: exit $status, expected $expected"
    cat "$work/out.txt"
    failures=$((failures + 1))
  else
    echo "ok: $what"
  fi
}
contains() {  # contains DESCRIPTION TEXT
  if ! grep -qF -- "$2" "$work/out.txt"; then
    echo "FAIL: $1: output lacks '$2'"
    cat "$work/out.txt"
    failures=$((failures + 1))
  fi
}

check "init writes a starter problem" 0 "$frlq" init "$work/starter"
check "the starter problem loads" 0 "$frlq" model "$work/starter"
contains "the starter has its spec" "Spec: travel"
check "init refuses a non-empty directory" 2 "$frlq" init "$work/starter"
contains "init names the problem" "overwrites nothing"
check "the starter model loads as a bare file" 0 "$frlq" model "$work/starter/model.yaml"
check "a bare model file" 0 "$frlq" model problems/two_mass_belt/model.yaml
contains "a bare model file is said to be one" "bare model file"
check "a bare model file with --bode" 0 "$frlq" model problems/two_mass_belt/model.yaml \
  --output motor_position_m --bode "$work/bode.csv" --points 20
[ "$(wc -l < "$work/bode.csv")" -eq 21 ] || { echo "FAIL: bode rows"; failures=$((failures + 1)); }
check "the free-floating structure as printed" 0 "$frlq" model \
  problems/iibm_axis1/model_free_structure.yaml
for command in identify tune evaluate run batch; do
  check "$command --example-config" 0 "$frlq" "$command" --example-config
  contains "$command example is commented" "# Example \`frlq $command"
done
[ "$failures" -eq 0 ] && echo PASS || { echo "$failures failure(s)"; exit 1; }
