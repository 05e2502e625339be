#!/usr/bin/env bash
# Scaling of `frlq batch`: jobs per second of the same batch, in the same run, with
#   local --jobs 1, local --jobs 2, mpirun -n 1, mpirun -n 2
# Under MPI rank 0 (the coordinator) also runs jobs, so "ranks" counts every process that runs
# jobs, the coordinator included (mpirun -n 1 is a coordinator running jobs by itself).
#
#   scripts/benchmark_batch_scaling.sh [--real] [--jobs-count N] [--spin-s S] [build_dir]
#
# Default batch: N (16) CPU-bound test-double jobs (tests/batch/fake_frlq_job.cc) of S (0.5) s of
# busy work each, so the figures measure the engine's parallelism (process start-up, scheduling,
# load balancing) rather than the numerics. --real: N `frlq evaluate` jobs on
# configs/paper_table2.yaml instead.
set -euo pipefail
cd "$(dirname "$0")/.."
real=0
count=16
spin=0.5
build=build
while (($#)); do
  case "$1" in
    --real) real=1 ;;
    --jobs-count) count="$2"; shift ;;
    --spin-s) spin="$2"; shift ;;
    *) build="$1" ;;
  esac
  shift
done
# FRLQ / FAKE_JOB override the programs (then nothing is built).
if [[ -z "${FRLQ:-}" ]]; then
  cmake --build "$build" --target frlq batch_fake_frlq_job -j2 > /dev/null
fi
frlq="${FRLQ:-$build/src/cli/frlq}"
fake="${FAKE_JOB:-$build/tests/batch/batch_fake_frlq_job}"
work="$(mktemp -d /tmp/frlq_batch_scaling_XXXX)"
trap 'rm -rf "$work"' EXIT
mpirun=(mpirun --oversubscribe)
[[ $(id -u) -eq 0 ]] && mpirun+=(--allow-run-as-root)

# One batch file per run (fresh output directory: a rerun into the same one would resume).
write_batch() {
  local out="$1"
  if ((real)); then
    {
      echo "batch_name: scaling"; echo "kind: evaluate"
      echo "base_config: configs/paper_table2.yaml"; echo "output_directory: $out"
      echo "jobs:"
      for ((i = 0; i < count; ++i)); do echo "  - {name: copy_$i}"; done
    }
  else
    {
      echo "batch_name: scaling"; echo "kind: evaluate"
      echo "base_config: tests/data/batch/base_config.yaml"; echo "output_directory: $out"
      echo "sweep:"
      echo "  fake.value: [$(seq -s ', ' 1 "$count")]"
      echo "  fake.spin_s: [$spin]"
    }
  fi
}

executable_args=()
((real)) || executable_args=(--job-executable "$fake")
run() {  # label, "batch options", launcher command...
  local label="$1" options="$2"; shift 2
  local out="$work/$(echo "$label" | tr ' ' '_')"
  write_batch "$out" > "$out.yaml"
  local start end
  start=$(date +%s.%N)
  "$@" batch "$out.yaml" $options "${executable_args[@]}" > /dev/null 2> "$out.err" ||
    { echo "run '$label' failed:"; cat "$out.err"; exit 1; }
  end=$(date +%s.%N)
  local ok
  ok=$(grep -c ',ok,' "$out/summary.csv" || true)
  printf '%-22s %6d %10.2f %10.2f\n' "$label" "$ok" "$(echo "$end - $start" | bc -l)" \
    "$(echo "$ok / ($end - $start)" | bc -l)"
}

echo "batch: $count $( ((real)) && echo "frlq evaluate jobs (configs/paper_table2.yaml)" || echo "test-double jobs of $spin s CPU each"); $(nproc) cores; $(date -u +%FT%TZ); git $(git rev-parse --short HEAD)"
printf '%-22s %6s %10s %10s\n' "run" "ok" "wall [s]" "jobs/s"
run "local --jobs 1" "--jobs 1" "$frlq"
run "local --jobs 2" "--jobs 2" "$frlq"
if command -v mpirun > /dev/null; then
  run "mpirun -n 1" "" "${mpirun[@]}" -n 1 "$frlq"
  run "mpirun -n 2" "" "${mpirun[@]}" -n 2 "$frlq"
else
  echo "mpirun not found: MPI rows skipped (install openmpi-bin)"
fi
