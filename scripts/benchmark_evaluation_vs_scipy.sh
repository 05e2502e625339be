#!/usr/bin/env bash
# Runs the C++ evaluation benchmark and the numpy/scipy version of the same evaluation on this
# machine, one after the other, and prints both times per evaluation and the ratio.
#   scripts/benchmark_evaluation_vs_scipy.sh [BUILD_DIR]
# BUILD_DIR (default build-release) must contain benchmarks/control_evaluation_benchmark (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build-release}"
BENCH="$BUILD_DIR/benchmarks/control_evaluation_benchmark"
if [[ ! -x "$BENCH" ]]; then
  echo "missing $BENCH: build it with" >&2
  echo "  cmake -S . -B $BUILD_DIR -DCMAKE_BUILD_TYPE=Release && cmake --build $BUILD_DIR --target control_evaluation_benchmark -j2" >&2
  exit 2
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
FRLQ_DUMP_MODEL="$TMP/model.json" taskset -c 0 "$BENCH" --benchmark_min_time=1 \
  --benchmark_format=json --benchmark_out="$TMP/cpp.json" --benchmark_out_format=json >/dev/null
taskset -c 0 /usr/bin/python3 scripts/benchmark_evaluation_vs_scipy.py "$TMP/model.json" 300 > "$TMP/py.json"
/usr/bin/python3 - "$TMP/cpp.json" "$TMP/py.json" <<'PY'
import json, sys
cpp = json.load(open(sys.argv[1])); py = json.load(open(sys.argv[2]))
times = {b["name"]: b["real_time"] for b in cpp["benchmarks"]}  # microseconds (Unit kMicrosecond)
print(f"machine: {cpp['context'].get('host_name','?')}, {cpp['context'].get('num_cpus','?')} cpus, "
      f"{cpp['context'].get('mhz_per_cpu','?')} MHz; numpy {py['numpy']}, scipy {py['scipy']}")
for name, t in times.items():
    print(f"  C++ {name:34s} {t:10.2f} us")
scipy_us = py["scipy_us_per_evaluation"]
print(f"  scipy evaluation (no margins)          {scipy_us:10.2f} us")
cpp_us = times["BM_EvaluateFrlqNoMargins"]
print(f"ratio scipy / C++ (same evaluation, no margins): {scipy_us / cpp_us:.1f}x")
print("scipy result:", json.dumps(py["result"]))
PY
