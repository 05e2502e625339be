#!/usr/bin/env bash
# Regenerates every canonical result under results/ from the shipped problem and configs:
#   identify_iibm/             calibrated 13th-order model (Ceres fit to the eq. (1) data)
#   identify_iibm_synthetic/   fit to the synthetic wide-band sweep (known parameters)
#   excite_iibm_closed_loop/, frf_iibm_closed_loop[_welch]/, identify_iibm_from_frf/
#                              simulated closed-loop FRF experiment -> FRF -> identification
#   tune_iibm_frlq/            tuned first-order FRLQ (NLopt)
#   tune_iibm_frlq_ipopt/      the same problem with Ipopt (sampled-response constraints)
#   tune_iibm_frlq_robust[_ipopt]/  the first-order FRLQ over three positions x identified
#                              draws, settling band backed off to 85 % (NLopt; Ipopt), spec yield
#   tune_iibm_frlq_peak/       tuned FRLQ with a first-order + peak weight
#   tune_iibm_pd/              tuned PD baseline
#   paper_reproduction/        the paper's Table 2 design and a PD on every model
#   run_iibm_axis1/            the main job's spec-compliance report
#   export_tune_iibm_frlq/     the tuned first-order design as C99 (double, float, 16-bit fixed
#                              point), coefficients, Octave/python-control scripts, export.json
#   batch_stroke_sweep/        12 tune jobs over carriage position x weight order x seed
# Exit status 0 even when a design misses the spec (the results say so); 2 on bad input.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${FRLQ_BUILD_DIR:-build}"
FRLQ="$BUILD_DIR/src/cli/frlq"
[[ -x "$FRLQ" ]] || { FRLQ_BUILD_DIR="$BUILD_DIR" scripts/build.sh || exit 1; }
run() {
  echo "== frlq $*"
  "$FRLQ" "$@"
  local status=$?
  [[ $status -eq 2 || $status -eq 3 ]] && { echo "frlq $* failed with status $status"; exit $status; }
  return 0
}
run identify configs/identify_iibm.yaml
run identify configs/identify_iibm_synthetic.yaml
# excite -> frf -> identify on a simulated closed-loop log of the IIBM axis (issue 14, docs/frf.md)
run excite configs/excite_iibm_closed_loop.yaml
run frf configs/frf_iibm_closed_loop.yaml
run frf configs/frf_iibm_closed_loop_welch.yaml
run identify configs/identify_iibm_from_frf.yaml
for c in tune_iibm_frlq tune_iibm_frlq_ipopt tune_iibm_frlq_robust tune_iibm_frlq_robust_ipopt \
         tune_iibm_frlq_peak tune_iibm_pd; do
  run tune "configs/$c.yaml" --quiet
done
run evaluate configs/paper_table2.yaml --designs configs/paper_designs.csv
run run problems/iibm_axis1
run export results/tune_iibm_frlq --output results/export_tune_iibm_frlq --quiet
# The batch from scratch: a batch resumes into an existing folder (finished jobs are kept and its
# marker keeps the commit that created the folder), so the committed folder is moved aside first
# and put back only when the batch fails; every job and the marker then come from this tree.
previous_batch=results/.batch_stroke_sweep.previous-$$
[[ -d results/batch_stroke_sweep ]] && mv results/batch_stroke_sweep "$previous_batch"
echo "== frlq batch configs/batch_stroke_sweep.yaml (from scratch)"
"$FRLQ" batch configs/batch_stroke_sweep.yaml
status=$?
if [[ $status -eq 2 || $status -eq 3 ]]; then
  rm -rf results/batch_stroke_sweep
  [[ -d "$previous_batch" ]] && mv "$previous_batch" results/batch_stroke_sweep
  echo "frlq batch configs/batch_stroke_sweep.yaml failed with status $status"
  exit "$status"
fi
rm -rf "$previous_batch"
