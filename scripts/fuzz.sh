#!/usr/bin/env bash
# Runs the libFuzzer targets of every frlq loader (tests/fuzz/*_fuzzer.cc) with ASan + UBSan.
#
#   scripts/fuzz.sh [--cpu-seconds S] [--jobs J] [TARGET...]
#
#   --cpu-seconds S  CPU seconds (user + system) per target (default 600 = the 10 CPU-minutes
#                    issue 15 asks). The fuzzer is stopped with SIGINT once its CPU time reaches
#                    S (checked every 2 s), so the budget holds on a loaded machine too, where
#                    a wall-clock limit would give a nice'd fuzzer almost nothing.
#   --jobs J         targets run at the same time (default 1; the machines have two cores)
#   --no-build       use the fuzzers already built
#   FRLQ_FUZZ_NICE   niceness of the fuzzers (default 10)
#   TARGET       e.g. tune_config batch_file (default: every target in tests/fuzz/CMakeLists.txt)
#
# Builds the fuzzers in the sanitizer build (scripts/build_asan.sh: build-asan, clang,
# -DFRLQ_BUILD_FUZZERS=ON; FRLQ_ASAN_BUILD_DIR overrides), seeds <build>/corpus/<target>/ with the
# shipped files listed in tests/fuzz/CMakeLists.txt and the regression corpus
# tests/data/fuzz_regressions/<target>/ (the corpus grows over runs), runs each target at
# nice 10, and prints a table: CPU seconds, executions, coverage, corpus size, findings.
# Findings (crash-*, timeout-*, oom-*, leak-*; slow-unit-* are listed but not counted) land in
# <build>/findings/<target>/: fix the bug, then copy the input into
# tests/data/fuzz_regressions/<target>/ so that CTest replays it.
# Exit status 1 when any target has a finding.
set -euo pipefail
cd "$(dirname "$0")/.."
cpu_budget=600
parallel=1
build_first=1
targets=()
while (($#)); do
  case "$1" in
    --cpu-seconds) cpu_budget="$2"; shift ;;
    --jobs) parallel="$2"; shift ;;
    --no-build) build_first=0 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) targets+=("$1") ;;
  esac
  shift
done

build="${FRLQ_ASAN_BUILD_DIR:-build-asan}"
list=tests/fuzz/CMakeLists.txt
# "<target>|<glob>,<glob>" entries of frlq_fuzz_targets.
mapfile -t entries < <(sed -n '/^set(frlq_fuzz_targets/,/)$/p' "$list" | grep -o '"[^"]*|[^"]*"' | tr -d '"')
if ((${#targets[@]} == 0)); then
  for e in "${entries[@]}"; do targets+=("${e%%|*}"); done
fi

if ((build_first)); then
  FRLQ_ASAN_BUILD_DIR="$build" scripts/build_asan.sh --target "${targets[@]/%/_fuzzer}"
fi

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
ticks=$(getconf CLK_TCK)
run_one() {
  local t="$1" corpus="$build/corpus/$1" findings="$build/findings/$1" log="$build/logs/$1.log"
  mkdir -p "$corpus" "$findings" "$(dirname "$log")"
  rm -f "$log.cpu"
  local glob seed
  for e in "${entries[@]}"; do
    [[ "${e%%|*}" == "$t" ]] || continue
    IFS=, read -ra globs <<< "${e#*|}"
    for glob in "${globs[@]}"; do
      for seed in $glob; do [[ -f "$seed" ]] && cp "$seed" "$corpus/seed-$(basename "$seed")"; done
    done
  done
  cp tests/data/fuzz_regressions/"$t"/* "$corpus"/ 2> /dev/null || true
  # libFuzzer's own -max_total_time (wall) is only a safety net here: 50x the CPU budget.
  nice -n "${FRLQ_FUZZ_NICE:-10}" "$build/tests/fuzz/${t}_fuzzer" -max_total_time=$((50 * cpu_budget)) -timeout=20 \
    -rss_limit_mb=2560 -malloc_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$corpus" > "$log" 2>&1 &
  local pid=$! used=0 now
  while kill -0 "$pid" 2> /dev/null; do
    sleep 2
    now=$(awk -v hz="$ticks" '{printf "%d", ($14 + $15) / hz}' "/proc/$pid/stat" 2> /dev/null) ||
      break
    used="$now"
    if ((used >= cpu_budget)); then
      echo "$used" > "$log.cpu"
      kill -INT "$pid" 2> /dev/null || true
      break
    fi
  done
  wait "$pid" 2> /dev/null || true
  [[ -s "$log.cpu" ]] || echo "$used" > "$log.cpu"
  local cpu execs cov size found
  cpu=$(cat "$log.cpu")
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}' | tail -1 || true)
  [[ -n "$execs" ]] || execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
  cov=$(grep -oE '(cov|ft): [0-9]+' "$log" | tail -2 | tr '\n' ' ' || true)
  size=$(find "$corpus" -type f | wc -l)
  # slow-unit-* (an input over 10 s of wall time) is not counted: on a loaded machine the wall
  # time of a nice'd process says little; replay it to judge (real hangs are timeout-*).
  found=$(find "$findings" -type f ! -name 'slow-unit-*' | wc -l)
  printf '%-20s %8s %12s %-20s %7s %8s\n' "$t" "${cpu:-?}" "${execs:-?}" "${cov:-?}" "$size" "$found"
}

printf '%-20s %8s %12s %-20s %7s %8s\n' target cpu_s executions coverage corpus findings
pids=()
summary="$build/fuzz_summary.$$.txt"
: > "$summary"
for t in "${targets[@]}"; do
  run_one "$t" >> "$summary" &
  pids+=($!)
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
done
wait
cat "$summary"
if grep -qE ' [1-9][0-9]*$' "$summary"; then
  echo "fuzz: findings in $build/findings/ (logs in $build/logs/)"
  exit 1
fi
echo "fuzz: no findings"
