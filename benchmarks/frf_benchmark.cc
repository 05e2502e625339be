// One million logged samples to an FRF (issue 14: < 1 s on one core). Cases: Welch H1 (Hann,
// 4096-sample segments, 50 % overlap: u and y spectra and their cross spectrum, coherence,
// discs), the closed-loop indirect estimate (three channels), and the exact periodic estimate
// (8192-sample periods). With FRLQ_DUMP_FRF_DATA=DIR the benchmark writes u.f64 and y.f64 (raw
// little-endian doubles) and h1.f64 (its H1 estimate: re, im per bin) for
// scripts/benchmark_frf_vs_scipy.sh, which times scipy.signal.csd/welch on the same data.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "frf/frf_estimate.h"

namespace {

constexpr Eigen::Index kSamples = 1'000'000;

struct Data {
  Eigen::VectorXd r, u, y;
};

const Data& TestData() {
  static const Data data = [] {
    Data d;
    std::mt19937_64 rng(42);
    std::normal_distribution<double> normal;
    d.r.resize(kSamples);
    d.u.resize(kSamples);
    d.y.resize(kSamples);
    double y1 = 0.0, y2 = 0.0, u1 = 0.0;
    for (Eigen::Index t = 0; t < kSamples; ++t) {
      d.r[t] = normal(rng);
      const double y = 1.9 * y1 - 0.95 * y2 + 0.02 * u1;  // a resonance at ~fs/28
      const double measured = y + 0.01 * normal(rng);
      d.u[t] = d.r[t] - 0.5 * measured;  // a proportional loop
      d.y[t] = measured;
      y2 = y1;
      y1 = y;
      u1 = d.u[t];
    }
    if (const char* dir = std::getenv("FRLQ_DUMP_FRF_DATA")) {
      std::ofstream(std::string(dir) + "/u.f64", std::ios::binary)
          .write(reinterpret_cast<const char*>(d.u.data()), sizeof(double) * kSamples);
      std::ofstream(std::string(dir) + "/y.f64", std::ios::binary)
          .write(reinterpret_cast<const char*>(d.y.data()), sizeof(double) * kSamples);
    }
    return d;
  }();
  return data;
}

frlq::frf::FrfOptions Options() {
  frlq::frf::FrfOptions o;
  o.welch.sample_rate_hz = 1000.0;
  o.welch.segment_samples = 4096;
  o.welch.overlap_samples = 2048;
  return o;
}

void BM_WelchH1_1M(benchmark::State& state) {
  const Data& d = TestData();
  frlq::frf::FrfEstimate e;
  for (auto _ : state) {
    e = frlq::frf::EstimateFrf(d.u, d.y, frlq::frf::FrfEstimator::kH1, Options());
    benchmark::DoNotOptimize(e.response.data());
  }
  if (const char* dir = std::getenv("FRLQ_DUMP_FRF_DATA")) {
    std::ofstream out(std::string(dir) + "/h1.f64", std::ios::binary);
    out.write(reinterpret_cast<const char*>(e.response.data()), sizeof(double) * 2 * e.size());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_WelchH1_1M)->Unit(benchmark::kMillisecond);

void BM_WelchIndirect_1M(benchmark::State& state) {
  const Data& d = TestData();
  for (auto _ : state) {
    auto e = frlq::frf::EstimateFrfIndirect(d.r, d.u, d.y, Options());
    benchmark::DoNotOptimize(e.response.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_WelchIndirect_1M)->Unit(benchmark::kMillisecond);

void BM_Periodic_1M(benchmark::State& state) {
  const Data& d = TestData();
  frlq::frf::PeriodicOptions o;
  o.sample_rate_hz = 1000.0;
  o.period_samples = 8192;
  for (int k = 1; k <= 4096; k += 7) o.excited_bins.push_back(k);
  const std::vector<frlq::frf::PeriodicRecord> records = {{d.u, d.y, {}}};
  for (auto _ : state) {
    auto e = frlq::frf::EstimateFrfPeriodic(records, o);
    benchmark::DoNotOptimize(e.response.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}
BENCHMARK(BM_Periodic_1M)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
