#!/usr/bin/env bash
# Fault tests of frlq's output safety (issue 15), run by CTest from the repository root:
#   output_safety_test.sh <scenario> <frlq> <fake_frlq_job>
# scenarios:
#   refusals      output paths that are not result folders (a folder of inputs, a file, '.', an
#                 empty path, the results root, --bode FOLDER / foreign file, a batch output that
#                 is a file) exit 2 before any computation, naming the flag or key and the path,
#                 and leave the target untouched
#   concurrent    20 rounds of two `frlq model --bode` and 3 of two `frlq identify` at once on
#                 one output: every round leaves a complete result; each run succeeds or fails
#                 clearly (exit 2, "holds its lock")
#   kill_tune     kill -9 a tune run at random points, 5 times; the next run completes and
#                 leaves no staging (*.tmp-*, *.old-*)
#   kill_batch    a second batch on a running batch's folder fails at once; kill -9 of the batch
#                 leaves no job process alive; the rerun finishes every job
#   disk_full     a full tmpfs: exit 2 with "No space left on device" and the path, the previous
#                 result intact, no temporary file left (skipped, status 77, when tmpfs cannot be
#                 mounted: not root)
#   all_or_nothing `frlq run` with a bad second tune config, a missing one, a missing problem, and
#                 batches whose base config is the batch file itself or whose sweep path has a
#                 typo: exit 2 before any computation, earlier results and records untouched
# Every scenario works in its own folder under /tmp; nothing under the repository is written.
set -uo pipefail
scenario="$1"
frlq="$2"
fake="$3"
repo="$(pwd)"
work="$(mktemp -d /tmp/frlq_safety_${scenario}_XXXX)"
mounted=""
background=()  # pids this script started, killed (by pid) on exit
cleanup() {
  local pid
  for pid in "${background[@]}"; do kill -9 "$pid" 2> /dev/null; done
  # Job processes that outlived a killed batch (a failure, reported below): by pid.
  for pid in $(pgrep -f "$work/batch/jobs" 2> /dev/null); do kill -9 "$pid" 2> /dev/null; done
  [[ -n "$mounted" ]] && umount "$mounted" 2> /dev/null
  rm -rf "$work"
}
trap cleanup EXIT
problem=problems/iibm_axis1

fail() { echo "FAIL ($scenario): $*" >&2; exit 1; }

# Runs "$@" and fails unless its exit status is $1; stdout/stderr in $work/out.txt, err.txt.
expect_status() {
  local want="$1"
  shift
  "$@" > "$work/out.txt" 2> "$work/err.txt"
  local got=$?
  [[ $got -eq $want ]] || fail "exit $got (expected $want) from: $* -- $(tail -c 600 "$work/err.txt")"
}
expect_message() {
  grep -qF -- "$1" "$work/err.txt" || fail "message lacks '$1': $(tail -c 600 "$work/err.txt")"
}
# Staging folders and temporary files anywhere below $1.
leftovers() { find "$1" \( -name '*.tmp-*' -o -name '*.old-*' \) -print 2> /dev/null; }
expect_no_leftovers() {
  local found
  found="$(leftovers "$1")"
  [[ -z "$found" ]] || fail "leftovers after the run: $found"
}
# Checksums of the files below $1, without lock files and this script's own out.txt / err.txt.
tree_sum() {
  (cd "$1" && find . -type f ! -name '*.frlq-lock' ! -name out.txt ! -name err.txt -print0 |
     sort -z | xargs -0 -r md5sum)
}

# A copy of a shipped config with some top-level keys replaced: config_copy SRC DEST key=value...
config_copy() {
  local src="$1" dest="$2"
  shift 2
  cp "$src" "$dest"
  local kv key value
  for kv in "$@"; do
    key="${kv%%=*}"
    value="${kv#*=}"
    if grep -q "^${key}:" "$dest"; then
      sed -i "s|^${key}:.*|${key}: ${value}|" "$dest"
    else
      sed -i "s|^\( *\)${key##*.}:.*|\1${key##*.}: ${value}|" "$dest"
    fi
  done
}

case "$scenario" in
  refusals)
    mkdir -p "$work/inputs" "$work/results/old_run" "$work/folder" "$work/sandbox"
    cp configs/*.yaml "$work/inputs/"
    printf '# readme\n' > "$work/README.md"
    printf '{"tool": "frlq"}\n' > "$work/results/old_run/.frlq-result"
    before="$(tree_sum "$work")"
    eval_config="$work/evaluate.yaml"
    config_copy configs/paper_table2.yaml "$eval_config" "output_directory=$work/evaluate_out"
    for target in "$work/inputs" "$work/README.md" "$work/results" "$work/README.md/x"; do
      expect_status 2 "$frlq" evaluate "$eval_config" --output "$target"
      expect_message "--output"
      expect_message "$target"
    done
    # '.' from a sandbox folder (so that a bug could not touch the repository).
    ln -s "$repo/problems" "$work/sandbox/problems"
    ln -s "$repo/configs" "$work/sandbox/configs"
    (cd "$work/sandbox" && expect_status 2 "$frlq" evaluate "$eval_config" --output .) || exit 1
    (cd "$work/sandbox" && expect_status 2 "$frlq" evaluate "$eval_config" --output ./) || exit 1
    config_copy configs/paper_table2.yaml "$work/empty_output.yaml" 'output_directory=""'
    expect_status 2 "$frlq" evaluate "$work/empty_output.yaml"
    expect_message "output_directory"
    expect_message "empty"
    # --bode: a folder, a file frlq did not write, an empty path.
    for target in "$work/folder" "$work/README.md" ""; do
      expect_status 2 "$frlq" model "$problem" --bode "$target"
      expect_message "--bode"
    done
    # tune and identify configs whose output_directory is a folder of inputs.
    config_copy configs/tune_iibm_pd.yaml "$work/tune.yaml" "output_directory=$work/inputs"
    expect_status 2 "$frlq" tune "$work/tune.yaml" --quiet
    expect_message "$work/tune.yaml"
    expect_message "output_directory"
    config_copy configs/identify_iibm.yaml "$work/identify.yaml" "output_directory=$work/results"
    expect_status 2 "$frlq" identify "$work/identify.yaml"
    expect_message "output_directory"
    # A batch whose output is a file.
    cat > "$work/batch.yaml" <<YAML
batch_name: b
kind: evaluate
base_config: tests/data/batch/base_config.yaml
output_directory: $work/README.md
YAML
    expect_status 2 "$frlq" batch "$work/batch.yaml" --job-executable "$fake"
    expect_message "output_directory"
    [[ "$(tree_sum "$work" | grep -v -E '  \./(evaluate|empty_output|tune|identify|batch)\.yaml$')" \
        == "$before" ]] || fail "a refused run changed files"
    [[ ! -e "$work/evaluate_out" ]] || fail "a refused run wrote a result"
    expect_no_leftovers "$work"
    ;;

  concurrent)
    for round in $(seq 1 20); do
      "$frlq" model "$problem" --bode "$work/bode.csv" --points 3000 > /dev/null 2> "$work/a.err" &
      a=$!
      "$frlq" model "$problem" --bode "$work/bode.csv" --points 3000 > /dev/null 2> "$work/b.err" &
      b=$!
      wait $a; sa=$?
      wait $b; sb=$?
      for pair in "$sa:$work/a.err" "$sb:$work/b.err"; do
        status="${pair%%:*}"
        file="${pair#*:}"
        if [[ $status -ne 0 ]]; then
          [[ $status -eq 2 ]] && grep -q "holds its lock" "$file" ||
            fail "round $round: exit $status: $(cat "$file")"
        fi
      done
      lines=$(wc -l < "$work/bode.csv")
      [[ $lines -eq 3001 ]] || fail "round $round: bode.csv has $lines lines, expected 3001"
      head -1 "$work/bode.csv" | grep -q '^frequency_hz,' || fail "round $round: bad header"
      expect_no_leftovers "$work"
    done
    config_copy configs/identify_iibm.yaml "$work/identify.yaml" "output_directory=$work/out"
    for round in $(seq 1 3); do
      "$frlq" identify "$work/identify.yaml" > /dev/null 2> "$work/a.err" &
      a=$!
      "$frlq" identify "$work/identify.yaml" > /dev/null 2> "$work/b.err" &
      b=$!
      wait $a; sa=$?
      wait $b; sb=$?
      for pair in "$sa:$work/a.err" "$sb:$work/b.err"; do
        status="${pair%%:*}"
        file="${pair#*:}"
        if [[ $status -ne 0 && $status -ne 1 ]]; then
          [[ $status -eq 2 ]] && grep -q "holds its lock" "$file" ||
            fail "identify round $round: exit $status: $(cat "$file")"
        fi
      done
      [[ -f "$work/out/.frlq-result" ]] || fail "identify round $round: no complete result"
      python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$work/out/fit.json" ||
        fail "identify round $round: fit.json missing or incomplete"
      expect_no_leftovers "$work"
    done
    ;;

  kill_tune)
    config_copy configs/tune_iibm_pd.yaml "$work/tune.yaml" "output_directory=$work/tune" \
      "optimizer.max_evaluations=200" "nlopt.global_max_evaluations=100" \
      "nlopt.local_max_evaluations=100"
    RANDOM=15
    for round in $(seq 1 5); do
      "$frlq" tune "$work/tune.yaml" --quiet > /dev/null 2>&1 &
      pid=$!
      background+=($pid)
      sleep "0.$((RANDOM % 9 + 1))$((RANDOM % 10))"
      kill -9 $pid 2> /dev/null
      wait $pid 2> /dev/null
      if [[ -d "$work/tune" ]]; then
        [[ -f "$work/tune/result.json" && -f "$work/tune/.frlq-result" ]] ||
          fail "round $round: an incomplete result after kill -9"
      fi
    done
    "$frlq" tune "$work/tune.yaml" --quiet > "$work/out.txt" 2> "$work/err.txt"
    status=$?
    [[ $status -eq 0 || $status -eq 1 ]] || fail "final tune run: exit $status: $(cat "$work/err.txt")"
    [[ -f "$work/tune/result.json" ]] || fail "final tune run wrote no result.json"
    expect_no_leftovers "$work"
    ;;

  kill_batch)
    cat > "$work/batch.yaml" <<YAML
batch_name: kill_test
kind: evaluate
base_config: tests/data/batch/base_config.yaml
output_directory: $work/batch
sweep:
  fake.value: [1, 2, 3, 4]
  fake.sleep_s: [2]
  fake.log: [$work/starts.log]
YAML
    "$frlq" batch "$work/batch.yaml" --jobs 2 --job-executable "$fake" > /dev/null 2>&1 &
    pid=$!
    background+=($pid)
    sleep 0.7
    # The batch folder is locked: a second batch on it fails at once.
    start=$(date +%s%N)
    expect_status 2 "$frlq" batch "$work/batch.yaml" --jobs 2 --job-executable "$fake"
    expect_message "holds its lock"
    (( ($(date +%s%N) - start) / 1000000 < 1500 )) || fail "the second batch did not fail fast"
    running=$(pgrep -f "$work/batch/jobs" | wc -l)
    [[ $running -ge 1 ]] || fail "no job running while the batch runs"
    kill -9 $pid
    wait $pid 2> /dev/null
    sleep 0.5
    orphans="$(pgrep -af "$work/batch/jobs")"
    [[ -z "$orphans" ]] || fail "job processes outlived the killed batch: $orphans"
    expect_status 0 "$frlq" batch "$work/batch.yaml" --jobs 2 --job-executable "$fake"
    for id in $(ls "$work/batch/jobs"); do
      [[ -f "$work/batch/jobs/$id/job.json" ]] || fail "job $id has no record"
    done
    [[ $(ls "$work/batch/jobs" | wc -l) -eq 4 ]] || fail "expected 4 jobs"
    expect_no_leftovers "$work/batch"
    ;;

  disk_full)
    mkdir -p "$work/full"
    mount -t tmpfs -o size=600k tmpfs "$work/full" 2> /dev/null || {
      echo "SKIP: cannot mount a tmpfs (needs root)"
      exit 77
    }
    mounted="$work/full"
    # A single file: the previous --bode CSV stays, no temporary file is left.
    expect_status 0 "$frlq" model "$problem" --bode "$work/full/bode.csv" --points 100
    sum="$(md5sum < "$work/full/bode.csv")"
    expect_status 2 "$frlq" model "$problem" --bode "$work/full/bode.csv" --points 20000
    expect_message "No space left on device"
    expect_message "$work/full/bode.csv"
    [[ "$(md5sum < "$work/full/bode.csv")" == "$sum" ]] || fail "the previous bode.csv changed"
    expect_no_leftovers "$work/full"
    rm -f "$work/full/bode.csv"
    # A result folder: measure an identify result; a tmpfs where one fits but not two.
    config_copy configs/identify_iibm.yaml "$work/identify.yaml" "output_directory=$work/full/out"
    config_copy configs/identify_iibm.yaml "$work/measure.yaml" "output_directory=$work/measure"
    "$frlq" identify "$work/measure.yaml" > /dev/null 2>&1
    size_k=$(du -sk "$work/measure" | cut -f1)
    umount "$work/full"
    mount -t tmpfs -o size=$((size_k * 3 / 2 + 16))k tmpfs "$work/full" || fail "remount"
    "$frlq" identify "$work/identify.yaml" > /dev/null 2> "$work/err.txt"
    [[ -f "$work/full/out/fit.json" ]] || fail "the first identify did not fit: $(cat "$work/err.txt")"
    before="$(tree_sum "$work/full/out")"
    expect_status 2 "$frlq" identify "$work/identify.yaml"
    expect_message "No space left on device"
    expect_message "$work/full/out"
    [[ "$(tree_sum "$work/full/out")" == "$before" ]] || fail "the previous result changed"
    expect_no_leftovers "$work/full"
    ;;

  all_or_nothing)
    # Previous results that must survive.
    for name in identify tune1 tune2 run; do
      mkdir -p "$work/$name"
      printf '{"tool": "frlq"}\n' > "$work/$name/.frlq-result"
      printf 'previous\n' > "$work/$name/previous.txt"
    done
    cp -r results/identify_iibm/calibrated_parameters.yaml "$work/identify/" 2> /dev/null
    before="$(tree_sum "$work")"
    config_copy configs/identify_iibm.yaml "$work/identify.yaml" "output_directory=$work/identify"
    config_copy configs/tune_iibm_frlq.yaml "$work/tune1.yaml" "output_directory=$work/tune1" \
      "parameters_file=$work/identify/calibrated_parameters.yaml"
    config_copy configs/tune_iibm_pd.yaml "$work/tune2.yaml" "output_directory=$work/tune2" \
      "parameters_file=$work/identify/calibrated_parameters.yaml"
    printf 'objectve: settling_time\n' >> "$work/tune2.yaml"  # a bad key in the second config
    write_run() {
      cat > "$work/run.yaml" <<YAML
output_directory: $work/run
identify: $work/identify.yaml
tune: [$work/tune1.yaml, $1]
labels: [first, second]
YAML
    }
    write_run "$work/tune2.yaml"
    start=$(date +%s)
    expect_status 2 "$frlq" run "$problem" --config "$work/run.yaml"
    expect_message "$work/tune2.yaml"
    expect_message "objectve"
    write_run "$work/missing_tune.yaml"
    expect_status 2 "$frlq" run "$problem" --config "$work/run.yaml"
    expect_message "missing_tune.yaml"
    write_run "$work/tune1.yaml"
    expect_status 2 "$frlq" run "$work/no_such_problem" --config "$work/run.yaml"
    expect_message "no_such_problem"
    (( $(date +%s) - start < 30 )) || fail "the refusals were not before the computation"
    [[ "$(tree_sum "$work" | grep -v '\.yaml$')" == "$(echo "$before" | grep -v '\.yaml$')" ]] ||
      fail "a failed run changed earlier results"

    # Batches: base config = the batch file itself; a typo in a sweep path. The previous batch's
    # records stay as they were.
    mkdir -p "$work/batch/jobs/0000-x"
    printf '{"tool": "frlq"}\n' > "$work/batch/.frlq-result"
    printf '{"id": "0000-x"}\n' > "$work/batch/jobs/0000-x/job.json"
    printf 'id,status\n' > "$work/batch/summary.csv"
    batch_before="$(tree_sum "$work/batch")"
    cat > "$work/self.yaml" <<YAML
batch_name: self
kind: tune
base_config: $work/self.yaml
output_directory: $work/batch
YAML
    expect_status 2 "$frlq" batch "$work/self.yaml"
    expect_message "batch file itself"
    cat > "$work/typo.yaml" <<YAML
batch_name: typo
kind: tune
base_config: $work/tune1.yaml
output_directory: $work/batch
sweep:
  optimizer.sed: [1, 2]
YAML
    expect_status 2 "$frlq" batch "$work/typo.yaml"
    expect_message "typo.yaml"
    expect_message "sed"
    [[ "$(tree_sum "$work/batch")" == "$batch_before" ]] || fail "a refused batch changed records"
    expect_no_leftovers "$work"
    ;;

  *)
    fail "unknown scenario"
    ;;
esac
echo "PASS ($scenario)"
