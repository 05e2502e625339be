#!/usr/bin/env bash
# Times a whole tuning run (configs/bench_tune_iibm_frlq.yaml) on one core, three repetitions,
# and prints wall time, evaluations and evaluations per second from result.json.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
FRLQ="$BUILD_DIR/src/cli/frlq"
[[ -x "$FRLQ" ]] || FRLQ_BUILD_DIR="$BUILD_DIR" scripts/build.sh
for i in 1 2 3; do
  start=$(date +%s.%N)
  status=0
  taskset -c 0 "$FRLQ" tune configs/bench_tune_iibm_frlq.yaml --quiet > /dev/null || status=$?
  end=$(date +%s.%N)
  /usr/bin/python3 - "$start" "$end" "$status" <<'PY'
import json, sys
start, end, status = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
r = json.load(open("results/bench_tune_iibm_frlq/result.json"))
o = r["optimizer"]
print(f"tuning run: {end - start:.3f} s wall (optimizer {o['wall_time_s']:.3f} s), "
      f"{o['evaluations']} evaluations ({o['evaluations'] / o['wall_time_s']:.0f}/s), "
      f"status {r['status']} (exit {status}), objective {r['objective_value']:.4g} m")
PY
done
