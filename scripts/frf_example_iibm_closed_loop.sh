#!/usr/bin/env bash
# The closed-loop FRF chain of issue 14 on problems/iibm_axis1, from one command:
#   excite (multisine within the command limit; simulated closed-loop log with encoder
#   quantization and noise) -> frf (periodic, indirect; Welch indirect as a cross-check)
#   -> identify (fit of the 13-state model to the estimated FRF) -> check against the truth.
#   scripts/frf_example_iibm_closed_loop.sh [FRLQ_BINARY]
# Writes results/{excite,frf,frf_..._welch,identify}_iibm_closed_loop* and prints, per fitted
# parameter, the estimate, its reported sd and (estimate - truth) / sd; exits 1 when a parameter
# is more than 3 sd from the value the log was simulated with
# (problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
FRLQ="${1:-build/src/cli/frlq}"
"$FRLQ" excite configs/excite_iibm_closed_loop.yaml
"$FRLQ" frf configs/frf_iibm_closed_loop.yaml
"$FRLQ" frf configs/frf_iibm_closed_loop_welch.yaml
status=0
"$FRLQ" identify configs/identify_iibm_from_frf.yaml > /dev/null || status=$?
check=0
/usr/bin/python3 - <<'PY' || check=$?
import csv, json, sys
fit = json.load(open("results/identify_iibm_from_frf/fit.json"))
truth = {}
for line in open("problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml"):
    line = line.split("#")[0].strip()
    if ":" in line and not line.startswith("parameters"):
        k, v = line.split(":", 1)
        truth[k.strip()] = float(v)
# Periodic and Welch (indirect, rectangular, one segment per period) estimates of the same log.
def read(path):
    rows = [r for r in csv.reader(l for l in open(path) if not l.startswith("#"))]
    return [complex(float(r[1]), float(r[2])) for r in rows[1:]]
p, w = read("results/frf_iibm_closed_loop/frf.csv"), read("results/frf_iibm_closed_loop_welch/frf.csv")
if len(p) == len(w):
    print(f"periodic vs Welch indirect estimate: largest relative difference {max(abs(a - b) / abs(a) for a, b in zip(p, w)):.2e} over {len(p)} lines")
else:
    print(f"periodic ({len(p)} lines) and Welch ({len(w)} bins) estimates on different grids")
print(f"identify status: {fit['status']}")
print(f"{'parameter':16s} {'estimate':>12s} {'sd':>10s} {'truth':>12s} {'(est-truth)/sd':>15s}")
worst = 0.0
for q in fit["parameters"]:
    t = truth.get(q["name"])
    sd = q.get("sd")
    if t is None or not isinstance(sd, (int, float)) or not sd > 0:
        print(f"{q['name']:16s} {q['value']:12.6g} {'n/a':>10s}  (not determined or no truth)")
        worst = float("inf")
        continue
    z = (q["value"] - t) / sd
    worst = max(worst, abs(z))
    print(f"{q['name']:16s} {q['value']:12.6g} {sd:10.3g} {t:12.6g} {z:15.2f}")
print(f"largest |estimate - truth| / sd: {worst:.2f} (must be <= 3)")
sys.exit(0 if worst <= 3.0 else 1)
PY
exit $(( status != 0 ? status : check ))
