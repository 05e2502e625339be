#!/usr/bin/env bash
# Identification speed against the numpy/scipy peer, in the same run, both pinned to one core:
# a 300-point 0.1-500 Hz sweep of the 13-state IIBM model at a random truth (every free
# parameter x U(0.6, 1.4) of Table 1, 2 % noise; made by the Python peer so both fit the same
# file) is fitted
#   - by `frlq identify` with the DEFAULT options (global stage, from Table 1), RUNS times: the
#     median of the fit's own total_time_s (fit.json; no file I/O);
#   - by scipy.optimize.least_squares (trf, 2-point Jacobian, eigendecomposition response) from
#     STARTS starts (Table 1 and log-uniform within a factor 1.5), what a numpy user needs to
#     find the lightly damped structure's minimum.
# Prints both times, both costs, whether each found the truth's minimum, and the ratio.
#   scripts/benchmark_identification_vs_scipy.sh [BUILD_DIR] [SEED] [STARTS] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build-release}"
SEED="${2:-3}"
STARTS="${3:-20}"
RUNS="${4:-5}"
FRLQ="$BUILD_DIR/src/cli/frlq"
if [[ ! -x "$FRLQ" ]]; then
  echo "missing $FRLQ: build it with" >&2
  echo "  cmake -S . -B $BUILD_DIR -DCMAKE_BUILD_TYPE=Release && cmake --build $BUILD_DIR --target frlq -j2" >&2
  exit 2
fi
LOAD_BEFORE="$(cut -d' ' -f1 /proc/loadavg)"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
/usr/bin/python3 scripts/benchmark_identification_vs_scipy.py make-data "$TMP/sweep.csv" "$SEED" > "$TMP/truth.json"
for run in $(seq 1 "$RUNS"); do
  cat > "$TMP/config.yaml" <<YAML
output_directory: $TMP/run$run
problem: problems/iibm_axis1
measured_output: motor_position_m
data: {file: $TMP/sweep.csv}
free_parameters:
  amplifier_gain: {initial: 1.0, lower: 0.1, upper: 1000.0}
  b_m: {lower: 7.12e-4, upper: 0.3}
  b_f: {lower: 0.1, upper: 1000.0}
  L_a: {lower: 1.0e-4, upper: 0.1}
  K_belt: {lower: 1.0e6, upper: 1.0e9}
  K_b: {lower: 1.0e3, upper: 1.0e6}
YAML
  taskset -c 0 "$FRLQ" identify "$TMP/config.yaml" > "$TMP/run$run.log" 2>&1 || true
done
taskset -c 0 /usr/bin/python3 scripts/benchmark_identification_vs_scipy.py fit "$TMP/sweep.csv" "$STARTS" "$SEED" > "$TMP/scipy.json"
/usr/bin/python3 - "$TMP" "$RUNS" "$LOAD_BEFORE" <<'PY'
import json, math, os, statistics, sys
tmp, runs, load_before = sys.argv[1], int(sys.argv[2]), sys.argv[3]
truth = json.load(open(f"{tmp}/truth.json"))
fits = [json.load(open(f"{tmp}/run{r}/fit.json")) for r in range(1, runs + 1)]
py = json.load(open(f"{tmp}/scipy.json"))
times = [f["summary"]["total_time_s"] for f in fits]
cpp = fits[0]
cpp_values = {p["name"]: p["value"] for p in cpp["parameters"]}
def worst_log_error(values):
    return max(abs(math.log(values[k] / truth[k])) for k in truth)
cpp_cost = cpp["summary"]["final_cost"]
print(f"frlq identify (default global fit, 6 parameters, 300 points), {runs} runs on one core:")
print(f"  median {1e3 * statistics.median(times):.1f} ms (min {1e3 * min(times):.1f}, max {1e3 * max(times):.1f});"
      f" status {cpp['status']}; cost {cpp_cost:.6g}; worst |ln(fit/truth)| {worst_log_error(cpp_values):.3g}")
print(f"scipy least_squares from {py['starts']} starts (numpy {py['numpy']}, scipy {py['scipy']}):")
costs = py["start_costs"]
near = sum(1 for c in costs if c <= cpp_cost * 1.001 + 1e-12)
print(f"  {1e3 * py['cpu_time_s']:.1f} ms CPU ({1e3 * py['time_per_start_s']:.1f} ms per start); best cost {py['best_cost']:.6g};"
      f" starts reaching frlq's minimum: {near}/{len(costs)}; worst |ln(fit/truth)| {worst_log_error(py['best_parameters']):.3g}")
print(f"ratio scipy ({py['starts']} starts) / frlq (default fit): {py['cpu_time_s'] / statistics.median(times):.1f}x")
print(f"load average (1 min): {load_before} before, {os.getloadavg()[0]:.2f} after"
      " (frlq's time is its wall time, scipy's its CPU time: load counts against frlq)")
PY
