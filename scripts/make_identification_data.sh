#!/usr/bin/env bash
# Regenerates the identification data in problems/iibm_axis1/data/ (deterministic):
#   eq1_analyzer_0p1_6hz.csv       eq. (1) sampled over 0.1-6 Hz (derived, not measured)
#   synthetic_sweep_0p1_500hz.csv  the 13th-order model at synthetic_sweep_true_parameters.yaml,
#                                  motor-encoder output, 300 points 0.1-500 Hz, 2 % complex noise,
#                                  4 outliers, seed 20261213
# Needs a built frlq (FRLQ=path/to/frlq, default build/src/cli/frlq) and /usr/bin/python3 with numpy.
set -euo pipefail
cd "$(dirname "$0")/.."
FRLQ="${FRLQ:-build/src/cli/frlq}"
DATA=problems/iibm_axis1/data
/usr/bin/python3 scripts/make_identification_data.py eq1 "$DATA/eq1_analyzer_0p1_6hz.csv"
clean="$(mktemp --suffix=.csv)"
trap 'rm -f "$clean"' EXIT
"$FRLQ" model problems/iibm_axis1 --parameters "$DATA/synthetic_sweep_true_parameters.yaml" \
  --bode "$clean" --output motor_position_m --from-hz 0.1 --to-hz 500 --points 300 > /dev/null
/usr/bin/python3 scripts/make_identification_data.py noise "$clean" \
  "$DATA/synthetic_sweep_0p1_500hz.csv" --seed 20261213 --noise 0.02
echo "wrote $DATA/eq1_analyzer_0p1_6hz.csv and $DATA/synthetic_sweep_0p1_500hz.csv"
