#!/usr/bin/env bash
# Times the canonical tuning configs as whole runs on one core (issue 10 item 7): each config once
# (or FRLQ_REPEATS times), with its output in a temporary directory (results/ is not touched),
# and prints per run the wall time, the per-stage wall times (result.json stage_wall_time_s), the
# optimizer's rows, evaluations, termination and starts, and the machine load beside it.
# Usage: scripts/benchmark_tune_configs.sh [CONFIG...]   (default: the canonical tune configs)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
FRLQ="$BUILD_DIR/src/cli/frlq"
[[ -x "$FRLQ" ]] || FRLQ_BUILD_DIR="$BUILD_DIR" scripts/build.sh
REPEATS="${FRLQ_REPEATS:-1}"
configs=("$@")
if [[ ${#configs[@]} -eq 0 ]]; then
  configs=(configs/tune_iibm_frlq.yaml configs/tune_iibm_frlq_ipopt.yaml
           configs/tune_iibm_frlq_robust.yaml configs/tune_iibm_frlq_robust_ipopt.yaml
           configs/tune_iibm_frlq_peak.yaml)
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for config in "${configs[@]}"; do
  name="$(basename "$config" .yaml)"
  sed "s#^output_directory: .*#output_directory: $work/$name#" "$config" > "$work/$name.yaml"
  for ((i = 1; i <= REPEATS; ++i)); do
    load="$(cut -d' ' -f1-3 /proc/loadavg)"
    start=$(date +%s.%N)
    status=0
    # CPU seconds (user + system) beside the wall: on the shared 2-core machine the wall time
    # grows with the load, the CPU time much less.
    /usr/bin/time -f "%U %S" -o "$work/$name.cpu" taskset -c 0 "$FRLQ" tune "$work/$name.yaml" \
      --quiet > /dev/null || status=$?
    end=$(date +%s.%N)
    cpu="$(awk '{print $1 + $2}' "$work/$name.cpu")"
    /usr/bin/python3 - "$name" "$start" "$end" "$status" "$load" "$work/$name/result.json" \
      "$cpu" <<'PY'
import json, sys
name, start, end, status, load, path, cpu = sys.argv[1:]
r = json.load(open(path))
o = r["optimizer"]
order = ["truth_models", "problem", "optimizer", "detailed_evaluation", "validation",
         "verification", "nonlinear_verification"]
t = r.get("stage_wall_time_s", {})
stages = ", ".join(f"{k} {t[k]:.3f}" for k in sorted(t, key=lambda k: order.index(k)
                                                       if k in order else len(order)))
print(f"{name}: {float(end) - float(start):.3f} s wall, {float(cpu):.2f} s CPU (load {load}); "
      f"stages [s]: {stages}")
print(f"  {o['backend']}: {r.get('constraint_rows', '?')} rows "
      f"(window {r.get('constraint_window_s', '?')} s), {o['evaluations']} evaluations, "
      f"termination {o['termination']}, {o.get('num_converged_starts', '?')} of "
      f"{len(o.get('starts', []))} starts converged (starts' optima {o.get('start_spread_x')} "
      f"apart in x, {o.get('start_spread_objective_fraction')} in f); status {r['status']} "
      f"(exit {status}), objective {r['objective_value']:.6g} {r['objective_unit']}")
v = r.get("robustness_validation")
if v:
    print(f"  validation: {v['line']}")
PY
  done
done
