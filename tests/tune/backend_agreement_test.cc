// The two backends on the canonical first-order configs themselves (issue 10 item 4):
// configs/tune_iibm_frlq.yaml (NLopt) and configs/tune_iibm_frlq_ipopt.yaml (Ipopt, the same
// problem) converge, by their tolerance tests, to the same optimum within 1 % (NLopt's starts'
// spread is printed). About 0.9 s for NLopt and 0.4-0.6 s for Ipopt on one core (measured
// 2026-12-17 on the shared 2-core VM at load 4; Ipopt took 10-15 s before its sampled rows were
// aggregated over 0.1 s windows, constraints.constraint_window_s); tests/tune/tuning_test.cc has
// the quick variant on a one-model problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tune/tuning_config.h"
#include "tune/tuning_run.h"

namespace frlq {
namespace {

// The agreement tolerance between backends (relative, on the worst-case objective in
// its physical unit); measured: 2.8e-7 (NLopt 0.012703956 m, Ipopt 0.012703959 m).
constexpr double kBackendAgreement = 0.01;

TuningOutcome RunConfig(const std::string& path) {
  return RunTuning(LoadTuningConfig(std::string(FRLQ_SOURCE_DIR) + "/" + path));
}

TEST(BackendAgreementLongTest, CanonicalFirstOrderConfigsConvergeToTheSameOptimum) {
  const TuningOutcome nlopt = RunConfig("configs/tune_iibm_frlq.yaml");
  const TuningOutcome ipopt = RunConfig("configs/tune_iibm_frlq_ipopt.yaml");
  for (const TuningOutcome* o : {&nlopt, &ipopt}) {
    ASSERT_EQ(o->status, TuningStatus::kSpecMet) << o->summary.FullReport();
    // Converged on the backend's tolerance test, not stopped on a budget.
    EXPECT_EQ(o->summary.termination, TerminationType::kConverged) << o->summary.FullReport();
    EXPECT_GE(o->summary.num_converged_starts, 1);
  }
  // NLopt's starts are reported, not required to agree: with the 100-evaluation ISRES stage per
  // start, both starts converged to within 3.4e-7 under GCC 12 -O3, but under clang 14 -O1 (the
  // sanitizer build) one of the two ended unconverged, 0.34 % above the other (2026-12-17). The
  // result is the best converged start, which is what must agree with Ipopt.
  std::printf("nlopt: %d of %zu starts converged, spread of the starts' objectives %.2e\n",
              nlopt.summary.num_converged_starts, nlopt.summary.starts.size(),
              nlopt.summary.start_objective_spread);
  const double a = nlopt.worst_objective_metric;
  const double b = ipopt.worst_objective_metric;
  EXPECT_LT(std::abs(a - b) / std::min(a, b), kBackendAgreement)
      << "nlopt " << a << " m, ipopt " << b << " m";
  std::printf("canonical first-order configs: nlopt %.9g m (%lld evaluations), ipopt %.9g m "
              "(%lld evaluations), relative difference %.2e (limit %.0e)\n",
              a, static_cast<long long>(nlopt.summary.num_evaluations), b,
              static_cast<long long>(ipopt.summary.num_evaluations),
              std::abs(a - b) / std::min(a, b), kBackendAgreement);
}

// The first-order + peak config (six free variables, Ipopt with exact gradients over 0.25 s
// constraint windows): every start converges on its tolerance test, and the starts agree on the
// optimum to the backend-agreement tolerance (measured 2026-12-17: 3 of 3 within 1e-6,
// 10.5 counts, 244 evaluations, 1.6-2.4 s at load 4; NLopt's COBYLA stopped on its budget with
// its starts 32 % apart).
TEST(BackendAgreementLongTest, PeakConfigConvergesFromEveryStartToOneOptimum) {
  const TuningOutcome peak = RunConfig("configs/tune_iibm_frlq_peak.yaml");
  ASSERT_EQ(peak.status, TuningStatus::kSpecMet) << peak.summary.FullReport();
  EXPECT_EQ(peak.summary.termination, TerminationType::kConverged) << peak.summary.FullReport();
  EXPECT_EQ(peak.summary.num_converged_starts, static_cast<int>(peak.summary.starts.size()))
      << peak.summary.FullReport();
  EXPECT_LT(peak.summary.start_objective_spread, kBackendAgreement) << peak.summary.FullReport();
  std::printf("peak config: %d of %zu starts converged, spread %.2e, %.9g m, %lld evaluations\n",
              peak.summary.num_converged_starts, peak.summary.starts.size(),
              peak.summary.start_objective_spread, peak.worst_objective_metric,
              static_cast<long long>(peak.summary.num_evaluations));
}

}  // namespace
}  // namespace frlq
