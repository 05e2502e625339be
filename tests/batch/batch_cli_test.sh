#!/usr/bin/env bash
# End-to-end tests of `frlq batch` (run by CTest from the repository root):
#   batch_cli_test.sh <scenario> <frlq> <fake_frlq_job>
# scenarios:
#   bad_file       a bad batch file exits 2 with a message naming file and key
#   local          a 6-job sweep of fake jobs (one failing) runs locally: exit 1, summary.csv
#                  rows and statuses, report.html, job.json for each job
#   resume         kill the batch after the first job finished, rerun: only the rest run
#   mpi            the same sweep locally (--jobs 2) and under `mpirun -n 3`: summary.csv equal
#                  apart from wall_time_s; also with rank 0 coordinating only (--coordinator-jobs
#                  0, --jobs 2 per worker) and after an MPI resume with one record removed
#   real_evaluate  real `frlq evaluate` jobs on configs/paper_table2.yaml, locally and under
#                  `mpirun -n 2`: equal summaries
# The fake jobs are the test double tests/batch/fake_frlq_job.cc passed with --job-executable.
set -uo pipefail
scenario="$1"
frlq="$2"
fake="$3"
work="$(mktemp -d /tmp/frlq_batch_cli_${scenario}_XXXX)"
trap 'rm -rf "$work"' EXIT
base="tests/data/batch/base_config.yaml"

fail() { echo "FAIL ($scenario): $*" >&2; exit 1; }

# Writes a sweep batch file with output directory $2 to $1; $3: extra fake settings per job.
write_sweep() {
  cat > "$1" <<YAML
batch_name: cli_sweep
kind: evaluate
base_config: $base
output_directory: $2
sweep:
  models.carriage_offsets_m: [[-0.25], [0.0], [0.25]]
  fake.value: [1.5, 2.5]
${3:-}
summary_columns:
  value: /value
  doubled: /nested/list/1
  spec_met: /spec_met
report:
  - {x: models.carriage_offsets_m, y: doubled, group_by: fake.value}
YAML
}

# summary.csv without the wall_time_s column.
strip_wall_time() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "wall_time_s") w = i }
           { line = ""; for (i = 1; i <= NF; ++i) if (i != w) line = line (line == "" ? "" : ",") $i;
             print line }' "$1"
}

mpirun_command() {
  command -v mpirun > /dev/null ||
    fail "mpirun not found: install openmpi-bin (scripts/setup.sh lists it)"
  local args=(--oversubscribe)
  [[ $(id -u) -eq 0 ]] && args+=(--allow-run-as-root)
  echo mpirun "${args[@]}"
}

case "$scenario" in
  bad_file)
    printf 'batch_name: x\nkind: evaluate\nbase_config: %s\noutput_directory: %s/o\nsweeep: {}\n' \
      "$base" "$work" > "$work/bad.yaml"
    "$frlq" batch "$work/bad.yaml" 2> "$work/err.txt"
    status=$?
    [[ $status -eq 2 ]] || fail "exit status $status, expected 2"
    grep -q "bad.yaml" "$work/err.txt" || fail "message does not name the file: $(cat "$work/err.txt")"
    grep -q "sweeep" "$work/err.txt" || fail "message does not name the key: $(cat "$work/err.txt")"
    [[ ! -e "$work/o" ]] || fail "a bad batch file created the output directory"
    ;;
  local)
    # Explicit jobs: "broken" exits 3 (failed), "unmet" exits 1 (spec not met); 6 sweep jobs ok.
    write_sweep "$work/b.yaml" "$work/out"
    cat >> "$work/b.yaml" <<YAML
jobs:
  - {name: broken, overrides: {fake.exit_code: 3}}
  - {name: unmet, overrides: {fake.exit_code: 1, fake.value: 9}}
YAML
    "$frlq" batch "$work/b.yaml" --jobs 2 --job-executable "$fake" > "$work/out.txt" 2> "$work/err.txt"
    status=$?
    [[ $status -eq 1 ]] || fail "exit status $status, expected 1 (a job failed); $(cat "$work/err.txt")"
    csv="$work/out/summary.csv"
    [[ -f "$csv" ]] || fail "no summary.csv"
    [[ $(wc -l < "$csv") -eq 9 ]] || fail "summary.csv has $(wc -l < "$csv") lines, expected 9"
    grep -q '^0000-broken,.*,failed,3,' "$csv" || fail "broken job not recorded as failed: $(cat "$csv")"
    grep -q '^0001-unmet,.*,spec_not_met,1,.*,9.0,18.0,false$' "$csv" || fail "unmet job: $(cat "$csv")"
    grep -q '^0005-carriage_offsets_m_0.0-value_2.5,.*,ok,0,.*,2.5,5.0,true$' "$csv" ||
      fail "sweep job row: $(cat "$csv")"
    [[ $(grep -c ',ok,0,' "$csv") -eq 6 ]] || fail "expected 6 ok jobs: $(cat "$csv")"
    [[ $(ls "$work/out/jobs" | wc -l) -eq 8 ]] || fail "expected 8 job directories"
    for d in "$work"/out/jobs/*; do [[ -f "$d/job.json" ]] || fail "no job.json in $d"; done
    grep -q 'status-fail' "$work/out/report.html" || fail "report has no failed badge"
    grep -q '"failed": 1' "$work/out/batch.json" || fail "batch.json counts"
    grep -q '0000-broken: failed (exit 3)' "$work/err.txt" || fail "stderr lacks the failure: $(cat "$work/err.txt")"
    # --dry-run lists everything as done now except the failed job, and writes nothing.
    "$frlq" batch "$work/b.yaml" --dry-run --job-executable "$fake" > "$work/dry.txt" ||
      fail "dry run failed"
    grep -q '^  run  0000-broken' "$work/dry.txt" || fail "dry run: $(cat "$work/dry.txt")"
    [[ $(grep -c '^  done ' "$work/dry.txt") -eq 7 ]] || fail "dry run: $(cat "$work/dry.txt")"
    ;;
  resume)
    write_sweep "$work/b.yaml" "$work/out" "  fake.sleep_s: [0.4]
  fake.log: [$work/runs.log]"
    "$frlq" batch "$work/b.yaml" --jobs 1 --job-executable "$fake" > /dev/null 2>&1 &
    pid=$!
    for _ in $(seq 1 200); do
      [[ -n "$(ls "$work"/out/jobs/*/job.json 2> /dev/null)" ]] && break
      sleep 0.05
    done
    kill -KILL "$pid"
    wait "$pid" 2> /dev/null
    sleep 0.6  # let an orphaned in-flight job finish; it has no job.json, so it reruns
    finished=( $(ls "$work"/out/jobs/*/job.json 2> /dev/null) )
    (( ${#finished[@]} >= 1 && ${#finished[@]} < 6 )) ||
      fail "${#finished[@]} jobs finished before the kill; expected 1..5"
    first_job="$(basename "$(dirname "${finished[0]}")")"
    "$frlq" batch "$work/b.yaml" --jobs 2 --job-executable "$fake" > "$work/out.txt" 2>&1 ||
      fail "rerun failed: $(cat "$work/out.txt")"
    grep -q "(.* run, ${#finished[@]} reused)" "$work/out.txt" || fail "rerun: $(cat "$work/out.txt")"
    [[ $(grep -c ',ok,0,' "$work/out/summary.csv") -eq 6 ]] || fail "not all jobs ok after resume"
    [[ $(grep -c "/$first_job/" "$work/runs.log") -eq 1 ]] ||
      fail "the job finished before the kill ran again: $(cat "$work/runs.log")"
    [[ $(sort -u "$work/runs.log" | wc -l) -eq 6 ]] || fail "not every job ran: $(cat "$work/runs.log")"
    ;;
  mpi)
    read -r -a mpirun <<< "$(mpirun_command)" || exit 1
    write_sweep "$work/local.yaml" "$work/local"
    write_sweep "$work/mpi.yaml" "$work/mpi"
    "$frlq" batch "$work/local.yaml" --jobs 2 --job-executable "$fake" > /dev/null 2> "$work/local.err" ||
      fail "local run: $(cat "$work/local.err")"
    "${mpirun[@]}" -n 3 "$frlq" batch "$work/mpi.yaml" --job-executable "$fake" > "$work/mpi.out" 2> "$work/mpi.err" ||
      fail "mpirun run: $(cat "$work/mpi.err")"
    grep -q "mpi, 3 processes" "$work/mpi.out" || fail "not an MPI run with 3 ranks: $(cat "$work/mpi.out")"
    # Output directories differ, so compare the rows without base paths: ids, values, statuses.
    diff <(strip_wall_time "$work/local/summary.csv") <(strip_wall_time "$work/mpi/summary.csv") ||
      fail "summary.csv differs between local and MPI runs"
    [[ $(wc -l < "$work/mpi/summary.csv") -eq 7 ]] || fail "MPI summary has $(wc -l < "$work/mpi/summary.csv") lines"
    grep -q '"mode": "mpi"' "$work/mpi/batch.json" || fail "batch.json mode"
    # Rank 0 coordinating only (--coordinator-jobs 0), two jobs at a time on each worker: the
    # same rows; then an MPI resume with one record removed runs that job only, the same rows.
    write_sweep "$work/coord.yaml" "$work/coord"
    "${mpirun[@]}" -n 3 "$frlq" batch "$work/coord.yaml" --job-executable "$fake" --jobs 2 \
      --coordinator-jobs 0 > "$work/coord.out" 2> "$work/coord.err" ||
      fail "coordinate-only run: $(cat "$work/coord.err")"
    grep -q "rank 0 coordinating only" "$work/coord.out" ||
      fail "rank 0 ran jobs: $(cat "$work/coord.out")"
    diff <(strip_wall_time "$work/local/summary.csv") <(strip_wall_time "$work/coord/summary.csv") ||
      fail "summary.csv differs between the local and the coordinate-only MPI run"
    victim="$(ls -d "$work"/coord/jobs/*/ | sed -n 3p)"
    rm "$victim/job.json"
    "${mpirun[@]}" -n 2 "$frlq" batch "$work/coord.yaml" --job-executable "$fake" \
      > "$work/resume.out" 2> "$work/resume.err" || fail "MPI resume: $(cat "$work/resume.err")"
    grep -q "(1 run, 5 reused)" "$work/resume.out" || fail "MPI resume: $(cat "$work/resume.out")"
    diff <(strip_wall_time "$work/local/summary.csv") <(strip_wall_time "$work/coord/summary.csv") ||
      fail "summary.csv differs after the MPI resume"
    ;;
  real_evaluate)
    config="configs/paper_table2.yaml"
    [[ -f "$config" ]] || fail "$config is missing (written with \`frlq evaluate\` by the evaluation helper)"
    read -r -a mpirun <<< "$(mpirun_command)" || exit 1
    for mode in local mpi; do
      cat > "$work/$mode.yaml" <<YAML
batch_name: paper_table2_$mode
kind: evaluate
base_config: $config
output_directory: $work/$mode
# No output_key / result_file overrides: every command writes result.json into output_directory.
jobs:
  - {name: as_configured}
  - {name: horizon_2s, overrides: {evaluation.horizon_s: 2.0}}
summary_columns:
  design_model: /design_model
  counts_per_metre: /counts_per_metre
YAML
    done
    "$frlq" batch "$work/local.yaml" --jobs 2 > /dev/null 2> "$work/local.err"
    status=$?
    [[ $status -le 1 ]] || fail "local run exit $status: $(cat "$work/local.err")"
    grep -q ',failed,' "$work/local/summary.csv" &&
      fail "an evaluate job failed: $(cat "$work/local.err")"
    grep -q ',rounded,' "$work/local/summary.csv" ||
      fail "summary lacks the result.json values: $(cat "$work/local/summary.csv")"
    "${mpirun[@]}" -n 2 "$frlq" batch "$work/mpi.yaml" > /dev/null 2> "$work/mpi.err"
    [[ $? -eq $status ]] || fail "MPI run exit status differs: $(cat "$work/mpi.err")"
    # Jobs run with --quiet: a finished job's stderr.txt holds no progress lines (paper_table2
    # writes none on success, so it is empty), locally and under MPI.
    for job in "$work"/local/jobs/* "$work"/mpi/jobs/*; do
      [[ ! -s "$job/stderr.txt" ]] || fail "$job/stderr.txt is not empty: $(head -3 "$job/stderr.txt")"
    done
    # Job results must be the same: compare the result.json of each job (minus provenance).
    for job in "$work"/local/jobs/*; do
      id="$(basename "$job")"
      /usr/bin/python3 - "$job/result/result.json" "$work/mpi/jobs/$id/result/result.json" <<'PY' ||
import json, sys
def load(p):
    d = json.load(open(p))
    d.pop("provenance", None)
    return d
sys.exit(0 if load(sys.argv[1]) == load(sys.argv[2]) else 1)
PY
        fail "result.json of $id differs between local and MPI runs"
    done
    diff <(strip_wall_time "$work/local/summary.csv" | cut -d, -f1,3-) \
         <(strip_wall_time "$work/mpi/summary.csv" | cut -d, -f1,3-) ||
      fail "summary.csv differs between local and MPI runs"
    ;;
  *)
    fail "unknown scenario"
    ;;
esac
echo "PASS ($scenario)"
