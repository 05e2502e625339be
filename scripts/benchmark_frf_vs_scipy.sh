#!/usr/bin/env bash
# One million samples to an FRF: frlq's Welch H1 (benchmarks/frf_benchmark, FFTW3) against
# scipy.signal (csd + two welch calls, what an H1 with coherence needs) on the same data in the
# same run, both on one core; prints the CPU times, the ratio, and the largest difference of the
# two H1 estimates (relative to |H1|).
#   scripts/benchmark_frf_vs_scipy.sh [BUILD_DIR]
# BUILD_DIR (default build-release) must contain benchmarks/frf_benchmark (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build-release}"
BENCH="$BUILD_DIR/benchmarks/frf_benchmark"
if [[ ! -x "$BENCH" ]]; then
  echo "missing $BENCH: build it with" >&2
  echo "  cmake -S . -B $BUILD_DIR -DCMAKE_BUILD_TYPE=Release && cmake --build $BUILD_DIR --target frf_benchmark -j2" >&2
  exit 2
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
FRLQ_DUMP_FRF_DATA="$TMP" taskset -c 0 "$BENCH" --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_format=json \
  --benchmark_out="$TMP/cpp.json" --benchmark_out_format=json >/dev/null
taskset -c 0 /usr/bin/python3 - "$TMP" <<'PY'
import json, os, sys, time
import numpy as np, scipy, scipy.signal as signal
tmp = sys.argv[1]
u = np.fromfile(os.path.join(tmp, "u.f64")); y = np.fromfile(os.path.join(tmp, "y.f64"))
kw = dict(fs=1000.0, window="hann", nperseg=4096, noverlap=2048, detrend="constant")
def h1():
    f, puy = signal.csd(u, y, **kw)
    _, puu = signal.welch(u, **kw)
    _, pyy = signal.welch(y, **kw)
    return puy / puu, np.abs(puy) ** 2 / (puu * pyy)
times = []
for _ in range(5):
    t0 = time.process_time(); h, c = h1(); times.append(time.process_time() - t0)
cpp = json.load(open(os.path.join(tmp, "cpp.json")))
med = {b["run_name"]: b["cpu_time"] for b in cpp["benchmarks"] if b.get("aggregate_name") == "median"}
ours = np.fromfile(os.path.join(tmp, "h1.f64")).view(np.complex128)
ref = h[1:len(ours) + 1]  # frlq drops DC (bin 0)
diff = np.max(np.abs(ours - ref) / np.abs(ref))
scipy_ms = 1e3 * np.median(times)
print(f"1,000,000 samples, Welch H1 (Hann 4096, 50 %), one core; numpy {np.__version__}, scipy {scipy.__version__}")
for name, ms in med.items():
    print(f"  frlq  {name:28s} {ms:8.1f} ms CPU")
print(f"  scipy csd + 2 x welch (H1, coherence)  {scipy_ms:8.1f} ms CPU")
c_ms = med.get("BM_WelchH1_1M")
if c_ms:
    print(f"ratio scipy / frlq (H1): {scipy_ms / c_ms:.2f}x")
print(f"largest |H1_frlq - H1_scipy| / |H1_scipy| over {len(ours)} bins: {diff:.3g}")
PY
