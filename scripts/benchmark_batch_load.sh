#!/usr/bin/env bash
# Load test of `frlq batch` (issue 15, item 9): a batch of N (10,000) short jobs of the test
# double tests/batch/fake_frlq_job.cc (each writes a one-file result directory and exits), run
#   local   frlq batch --jobs 2          (the local engine: threads spawning job processes)
#   mpi-R   mpirun -n R frlq batch       for each R in --ranks (default "2 3")
# then a resume of the finished local batch with one job record removed (9,999 finished).
#
#   scripts/benchmark_batch_load.sh [--jobs-count N] [--ranks "2 3"] [--coordinator-jobs C]
#                                   [--sample-s S] [--resume-repeats K] [build_dir]
#
# --coordinator-jobs C is passed to the MPI runs (default 0: rank 0 only coordinates, so its CPU
# is the coordination cost alone; "auto" leaves frlq's rule, under 16 ranks rank 0 runs jobs too).
#
# For every run it prints: wall time and jobs/s end to end; the CPU seconds the frlq processes
# spent themselves (user + system, job processes excluded: /proc/<pid>/stat utime + stime,
# sampled every S = 0.1 s, so up to S per process is missed at exit) as "dispatch overhead" per
# job, and for rank 0 (the MPI coordinator) alone; the resident set size of each frlq process
# at 10 %, 50 % and 90 % of the run and its peak (memory flat = no growth with the job count
# beyond the job records); and whether summary.csv is right (N rows, every status ok, the value
# column equal to the swept fake.value, the same rows locally and under MPI apart from
# wall_time_s). The resume is repeated K (5) times, each with another job.json removed: wall and
# CPU (user + system, /usr/bin/time) of every repeat, and the summary checked after each. At the
# end the three goals of issue 15 item 9 with their verdicts: coordinator (rank 0) CPU per job
# <= 1 ms, worker RSS flat (90 % - 10 % <= 5 MB), resume < 1 s wall in every repeat. Exit status
# 1 when a summary is wrong or a resume takes 1 s or more.
# FRLQ / FAKE_JOB override the programs (then nothing is built). Run it at low priority on a
# shared machine: nice -n 15 scripts/benchmark_batch_load.sh build-dir.
set -euo pipefail
cd "$(dirname "$0")/.."
count=10000
ranks="2 3"
coordinator_jobs=0
sample=0.1
resume_repeats=5
build=build
while (($#)); do
  case "$1" in
    --jobs-count) count="$2"; shift ;;
    --ranks) ranks="$2"; shift ;;
    --coordinator-jobs) coordinator_jobs="$2"; shift ;;
    --sample-s) sample="$2"; shift ;;
    --resume-repeats) resume_repeats="$2"; shift ;;
    *) build="$1" ;;
  esac
  shift
done
if [[ -z "${FRLQ:-}" ]]; then
  nice -n 15 cmake --build "$build" --target frlq batch_fake_frlq_job -j1 > /dev/null
fi
frlq="$(realpath "${FRLQ:-$build/src/cli/frlq}")"
fake="$(realpath "${FAKE_JOB:-$build/tests/batch/batch_fake_frlq_job}")"
work="$(mktemp -d /tmp/frlq_batch_load_XXXX)"
trap 'rm -rf "$work"' EXIT
mpirun=(mpirun --oversubscribe)
[[ $(id -u) -eq 0 ]] && mpirun+=(--allow-run-as-root)
ticks=$(getconf CLK_TCK)
status=0

write_batch() {  # $1 batch file, $2 output directory
  {
    echo "batch_name: load"
    echo "kind: evaluate"
    echo "base_config: tests/data/batch/base_config.yaml"
    echo "output_directory: $2"
    echo "sweep:"
    echo "  fake.value: [$(seq -s ', ' 1 "$count")]"
    echo "summary_columns:"
    echo "  value: /value"
  } > "$1"
}

# Runs "$@" in the background and samples every frlq batch process of batch file $batch
# (the ranks under mpirun; not the job processes) until it exits. Prints the figures.
measure() {
  local label="$1"
  shift
  local samples="$work/$label.samples"
  : > "$samples"
  local start end
  start=$(date +%s.%N)
  "$@" > "$work/$label.out" 2> "$work/$label.err" &
  local top=$!
  while kill -0 "$top" 2> /dev/null; do
    local now
    now=$(date +%s.%N)
    for pid in $(pgrep -f -- "^$frlq batch $batch" || true); do
      [[ -r /proc/$pid/stat ]] || continue
      local stat rss rank
      stat=$(cut -d' ' -f14,15 "/proc/$pid/stat" 2> /dev/null) || continue
      rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2> /dev/null) || continue
      # The process may exit between the reads: a vanished /proc entry is skipped, never fatal.
      rank=$( { tr '\0' '\n' < "/proc/$pid/environ"; } 2> /dev/null \
                | sed -n 's/^OMPI_COMM_WORLD_RANK=//p') || continue
      echo "$now $pid ${stat% *} ${stat#* } ${rss:-0} ${rank:-0}" >> "$samples"
    done
    sleep "$sample"
  done
  local rc=0
  wait "$top" || rc=$?
  end=$(date +%s.%N)
  awk -v figures="$work/figures" -v label="$label" -v start="$start" -v end="$end" -v n="$count" -v hz="$ticks" -v rc="$rc" '
    { t[NR] = $1; pid[NR] = $2; cpu[$2] = ($3 + $4) / hz; rss[NR] = $5; rank[$2] = $6
      if (!($2 in first)) { first[$2] = NR; order[++np] = $2 } }
    END {
      wall = end - start
      printf "%-8s wall %7.2f s  %7.0f jobs/s  exit %d\n", label, wall, n / wall, rc
      total = 0
      for (k = 1; k <= np; ++k) total += cpu[order[k]]
      printf "%-8s dispatch overhead (CPU of the frlq processes): %.3f s = %.1f us/job\n",
             label, total, 1e6 * total / n
      for (k = 1; k <= np; ++k) {
        p = order[k]; m = 0; c = 0
        for (i = 1; i <= NR; ++i) if (pid[i] == p) { c++; s[c] = rss[i]; if (rss[i] > m) m = rss[i] }
        printf "%-8s   rank %d (pid %d): CPU %.3f s (%.1f us/job); RSS MB at 10/50/90 %% %.1f / %.1f / %.1f, peak %.1f\n",
               label, rank[p], p, cpu[p], 1e6 * cpu[p] / n, s[int(0.1 * c) + 1] / 1024,
               s[int(0.5 * c) + 1] / 1024, s[int(0.9 * c) + 1] / 1024, m / 1024
        # Machine-readable lines for the verdicts at the end.
        growth = (s[int(0.9 * c) + 1] - s[int(0.1 * c) + 1]) / 1024
        printf "FIGURE %s rank%d cpu_us_per_job %.1f rss_growth_mb %.1f cpu_s %.3f wall_s %.3f\n",
               label, rank[p], 1e6 * cpu[p] / n, growth, cpu[p], wall >> figures
      }
    }' "$samples"
}

check_summary() {  # $1 label, $2 summary.csv
  local csv="$2"
  local rows ok
  rows=$(($(wc -l < "$csv") - 1))
  ok=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "status") s = i; if ($i == "value") v = i; if ($i == "fake.value") f = i } next }
                $s == "ok" && $v == $f { ++good } END { print good + 0 }' "$csv")
  if ((rows == count && ok == count)); then
    echo "$1 summary: $rows rows, $ok ok with value = fake.value: correct"
  else
    echo "$1 summary: WRONG ($rows rows, $ok ok with value = fake.value; expected $count)"
    status=1
  fi
}

strip_wall_time() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "wall_time_s") w = i }
           { line = ""; for (i = 1; i <= NF; ++i) if (i != w) line = line (line == "" ? "" : ",") $i;
             print line }' "$1"
}

echo "batch load: $count jobs of $(basename "$fake"), $(nproc) cores, $(date -u +%FT%TZ)," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg), MPI rank 0 jobs: $coordinator_jobs"
: > "$work/figures"
batch="$work/local.yaml"
write_batch "$batch" "$work/local"
measure local "$frlq" batch "$batch" --job-executable "$fake" --jobs 2
check_summary local "$work/local/summary.csv"
strip_wall_time "$work/local/summary.csv" > "$work/local.rows"

for r in $ranks; do
  batch="$work/mpi$r.yaml"
  write_batch "$batch" "$work/mpi$r"
  coordinator=()
  [[ "$coordinator_jobs" != auto ]] && coordinator=(--coordinator-jobs "$coordinator_jobs")
  measure "mpi-$r" "${mpirun[@]}" -n "$r" "$frlq" batch "$batch" --job-executable "$fake" \
    "${coordinator[@]}"
  check_summary "mpi-$r" "$work/mpi$r/summary.csv"
  # batch.json: rank 0's CPU on worker messages alone (its idle polling excluded).
  message=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["coordinator_message_cpu_s"])' \
              "$work/mpi$r/batch.json")
  awk -v m="$message" -v n="$count" -v r="$r" 'BEGIN {
    printf "mpi-%s    rank 0 on worker messages: %.3f s CPU = %.1f us per dispatched job\n", r, m, 1e6 * m / n
    printf "FIGURE mpi-%s message cpu_us_per_job %.1f\n", r, 1e6 * m / n >> "'"$work/figures"'" }'
  if ! strip_wall_time "$work/mpi$r/summary.csv" | sed "s#$work/mpi$r#OUT#g" |
      cmp -s - <(sed "s#$work/local#OUT#g" "$work/local.rows"); then
    echo "mpi-$r summary: rows differ from the local run"
    status=1
  fi
done

# The coordinator's idle cost: rank 0 polls for messages (MPI_Iprobe, then a 1 ms sleep when
# none is waiting), ~1,000 wake-ups per second whatever the job rate. Measured with 2 ranks on
# 3 jobs that sleep 5 s each (rank 0 has nothing to do but poll): its CPU per second of wall,
# which the goals below subtract from the MPI runs to give the CPU per dispatched job.
if [[ -n "$ranks" ]]; then
  batch="$work/idle.yaml"
  {
    echo "batch_name: idle"
    echo "kind: evaluate"
    echo "base_config: tests/data/batch/base_config.yaml"
    echo "output_directory: $work/idle"
    echo "sweep:"
    echo "  fake.value: [1, 2, 3]"
    echo "  fake.sleep_s: [5]"
  } > "$batch"
  saved_count=$count
  count=3
  measure idle "${mpirun[@]}" -n 2 "$frlq" batch "$batch" --job-executable "$fake" \
    --coordinator-jobs 0
  count=$saved_count
fi

# Resume: every job finished but one (its job.json removed), repeated with another job each time.
batch="$work/local.yaml"
resume=0
for ((k = 1; k <= resume_repeats; ++k)); do
  victim=$(find "$work/local/jobs" -mindepth 1 -maxdepth 1 -type d | sort |
             sed -n "$(((count * k) / (resume_repeats + 1) + 1))p")
  rm -f "$victim/job.json"
  /usr/bin/time -f "%e %U %S" -o "$work/resume.time" \
    "$frlq" batch "$batch" --job-executable "$fake" --jobs 2 > "$work/resume.out" \
    2> "$work/resume.err" || true
  read -r wall user system < "$work/resume.time"
  echo "resume $k: $((count - 1)) finished + 1 to run: wall $wall s, CPU $user user + $system system s;" \
    "$(tail -1 "$work/resume.out")"
  resume=$(awk -v a="$resume" -v b="$wall" 'BEGIN { print (b > a ? b : a) }')
  check_summary "resume $k" "$work/local/summary.csv"
  if ! strip_wall_time "$work/local/summary.csv" | cmp -s - "$work/local.rows"; then
    echo "resume $k summary: rows differ from the clean run"
    status=1
  fi
done
awk -v r="$resume" 'BEGIN { exit !(r < 1.0) }' || { echo "resume: worst $resume s, expected < 1 s"; status=1; }

# The three goals (issue 15 item 9), from the figures above.
echo "goals:"
awk -v resume="$resume" '
  $2 == "idle" && $3 == "rank0" { idle = $9 / $11 }
  $2 ~ /^mpi-/ && $3 == "rank0" { c = $5 + 0; if (c > coord) coord = c; seen = 1 }
  $2 ~ /^mpi-/ && $3 == "message" { m = $5 + 0; if (m > message) message = m }
  $2 ~ /^mpi-/ && $3 != "rank0" && $3 != "message" { g = $7 + 0; if (g > growth) growth = g; workers = 1 }
  $2 == "local" { local_cpu = $5 + 0; local_growth = $7 + 0 }
  END {
    if (seen) {
      printf "  coordinator: rank 0 CPU %.0f us/job over the whole run (worst MPI run; start-up, planning, outputs and ~1,000 idle polls per s included)\n", coord
      printf "  coordinator idle polling: %.1f ms CPU per s of wall (2 ranks, jobs sleeping)\n", 1e3 * idle
      printf "  coordinator: %.0f us of CPU per dispatched job on worker messages (worst MPI run) = %.0f jobs/s sustainable: %s (goal <= 1000 us, >= 1,000 jobs/s)\n",
             message, (message > 0 ? 1e6 / message : 0), (message <= 1000 ? "met" : "NOT met")
    }
    printf "  local engine: %.0f us/job\n", local_cpu
    if (workers) printf "  memory: worker RSS growth 10 -> 90 %% at most %.1f MB, local %.1f MB: %s (goal <= 5 MB)\n",
                        growth, local_growth, ((growth <= 5 && local_growth <= 5) ? "flat" : "NOT flat")
    printf "  resume: worst of the repeats %.3f s wall: %s (goal < 1 s)\n", resume, ((resume < 1) ? "met" : "NOT met")
  }' "$work/figures"
exit "$status"
