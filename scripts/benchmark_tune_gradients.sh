#!/usr/bin/env bash
# Times the Ipopt tuning run of a config (default configs/tune_iibm_frlq_ipopt.yaml) with exact
# gradients and with finite-difference gradients (optimizer.gradients), one core each, K
# repetitions (default 3), and prints CPU and wall time, evaluations, gradient sets, iterations
# and the optimum of each, then the CPU ratio. The runs write to a temporary folder (the
# config's output_directory is replaced), so no result under results/ is touched.
#   scripts/benchmark_tune_gradients.sh [CONFIG] [K]
# FRLQ_BUILD_DIR (default build) must hold src/cli/frlq (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
CONFIG="${1:-configs/tune_iibm_frlq_ipopt.yaml}"
REPEATS="${2:-3}"
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
FRLQ="$BUILD_DIR/src/cli/frlq"
if [[ ! -x "$FRLQ" ]]; then
  echo "missing $FRLQ: build it with cmake --build $BUILD_DIR --target frlq" >&2
  exit 2
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
for method in exact finite_difference; do
  # Same config, another output folder, the method written after `backend:`.
  sed -e "s|^output_directory:.*|output_directory: $TMP/$method|" \
      -e "s|^\(  backend: ipopt\)|\1\n  gradients: $method|" "$CONFIG" > "$TMP/$method.yaml"
  grep -q "gradients: $method" "$TMP/$method.yaml" || { echo "no 'backend: ipopt' in $CONFIG" >&2; exit 2; }
  for ((i = 1; i <= REPEATS; ++i)); do
    rm -rf "$TMP/$method"
    status=0
    /usr/bin/time -f "%U %S %e" -o "$TMP/time" taskset -c 0 nice -n 15 "$FRLQ" tune "$TMP/$method.yaml" --quiet \
      > /dev/null || status=$?
    /usr/bin/python3 - "$TMP/$method/result.json" "$TMP/time" "$method" "$status" <<'PY' | tee -a "$TMP/lines"
import json, sys
r = json.load(open(sys.argv[1]))
user, system, wall = map(float, open(sys.argv[2]).read().split()[-3:])
o = r["optimizer"]
print(f"{sys.argv[3]:17s} cpu {user + system:7.3f} s  wall {wall:7.3f} s  evaluations {o['evaluations']:6d}  "
      f"gradient sets {o['gradient_evaluations']:4d}  iterations {o['iterations']:4d}  "
      f"objective {r['objective_value']:.9g}  status {r['status']} (exit {sys.argv[4]})  [{o['algorithm']}]")
PY
  done
done
/usr/bin/python3 - "$TMP/lines" <<'PY'
import sys, statistics
cpu = {}
for line in open(sys.argv[1]):
    f = line.split()
    cpu.setdefault(f[0], []).append(float(f[2]))
e, d = statistics.median(cpu["exact"]), statistics.median(cpu["finite_difference"])
print(f"median CPU: exact {e:.3f} s, finite differences {d:.3f} s, ratio {d / e:.2f}x")
PY
