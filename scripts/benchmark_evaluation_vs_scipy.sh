#!/usr/bin/env bash
# Runs the C++ evaluation benchmark and the numpy/scipy version of the same evaluation (blocked
# propagation of the step, the fastest numpy form; scipy.signal.dlsim is not a fair peer) in
# the same run, both pinned to one core, and prints CPU time per evaluation and the ratio for
# each model (raw Table 1 / calibrated) and controller mode (sampled-data / continuous).
#   scripts/benchmark_evaluation_vs_scipy.sh [BUILD_DIR]
# BUILD_DIR (default build-release) must contain benchmarks/control_evaluation_benchmark (Release;
# FRLQ_NATIVE=ON, the default, for the machine's vector units).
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
FRLQ_DUMP_MODEL="$TMP/model.json" taskset -c 0 "$BENCH" --benchmark_min_time=0.5 \
  --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_format=json --benchmark_out="$TMP/cpp.json" --benchmark_out_format=json >/dev/null
taskset -c 0 /usr/bin/python3 scripts/benchmark_evaluation_vs_scipy.py "$TMP/model.json" 200 > "$TMP/py.json"
/usr/bin/python3 - "$TMP/cpp.json" "$TMP/py.json" <<'PY'
import json, sys
cpp = json.load(open(sys.argv[1])); py = json.load(open(sys.argv[2]))
# CPU time, median of the repetitions (microseconds: Unit kMicrosecond).
cpu = {}
for b in cpp["benchmarks"]:
    if b.get("aggregate_name") == "median":
        cpu[b.get("label") or b["run_name"]] = b["cpu_time"]
ctx = cpp["context"]
print(f"machine: {ctx.get('host_name','?')}, {ctx.get('num_cpus','?')} cpus, "
      f"{ctx.get('mhz_per_cpu','?')} MHz, load {ctx.get('load_avg','?')}; "
      f"numpy {py['numpy']}, scipy {py['scipy']}; CPU time per evaluation, one core")
for name, t in cpu.items():
    print(f"  C++ {name:45s} {t:10.2f} us")
print("ratio scipy / C++ (same evaluation, no margins):")
for key, scipy_us in py["cpu_us_per_evaluation"].items():
    cpp_us = cpu.get(f"{key}/no_margins")
    if cpp_us:
        print(f"  {key:28s} scipy {scipy_us:9.1f} us   C++ {cpp_us:7.2f} us   ratio {scipy_us / cpp_us:6.1f}x")
print("margin cost (with / without, C++):")
for key in py["cpu_us_per_evaluation"]:
    a, b = cpu.get(f"{key}/margins"), cpu.get(f"{key}/no_margins")
    if a and b:
        print(f"  {key:28s} {a / b:5.2f}x")
print("scipy results:", json.dumps(py["result"]))
PY
