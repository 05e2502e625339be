// The two backends on the canonical first-order and robust configs themselves (issue 10 item 4):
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

// The canonical robust configs (issue 10 items 6 and 7): three carriage positions x the
// identification's draws (nine truth models, margins, 10 V, the settling band backed off to
// 85 %), configs/tune_iibm_frlq_robust.yaml (NLopt) and configs/tune_iibm_frlq_robust_ipopt.yaml
// (Ipopt, exact gradients): both converge on their tolerance tests (every Ipopt start), the two
// backends agree within 1 %, and the design meets the spec on the validation plants (measured 2026-12-18:
// NLopt 0.0134852 m, Ipopt 0.0134852 m; 600/600 validation plants, worst settling 0.4988 s).
TEST(BackendAgreementLongTest, CanonicalRobustConfigsConvergeToTheSameOptimum) {
  const TuningOutcome nlopt = RunConfig("configs/tune_iibm_frlq_robust.yaml");
  const TuningOutcome ipopt = RunConfig("configs/tune_iibm_frlq_robust_ipopt.yaml");
  for (const TuningOutcome* o : {&nlopt, &ipopt}) {
    ASSERT_EQ(o->status, TuningStatus::kSpecMet) << o->summary.FullReport();
    EXPECT_EQ(o->summary.termination, TerminationType::kConverged) << o->summary.FullReport();
    EXPECT_GE(o->summary.num_converged_starts, 1) << o->summary.FullReport();
    ASSERT_TRUE(o->validation.has_value());
    // The yield is a property of the design, not of the backend; it is printed, and must not
    // fall back to the unbacked-off design's 43/600 (a 90 % yield is the floor asserted here).
    EXPECT_GE(o->validation->spec_met, (9 * o->validation->plants) / 10) << o->validation->Line();
  }
  // Ipopt's starts all converge (2 of 2 for optimizer seeds 1-4). NLopt's are reported, as on
  // the first-order configs: with seed 1 both converge (GCC 12 -O3), but COBYLA has a local
  // minimum of the constraint violation (0.092) on the backed-off problem, and with seed 3 (or
  // 200 ISRES evaluations instead of 300) one start ends there, infeasible (measured
  // 2026-12-18); the result is then the other start's converged optimum.
  EXPECT_EQ(ipopt.summary.num_converged_starts, static_cast<int>(ipopt.summary.starts.size()))
      << ipopt.summary.FullReport();
  std::printf("nlopt: %d of %zu starts converged\n", nlopt.summary.num_converged_starts,
              nlopt.summary.starts.size());
  const double a = nlopt.worst_objective_metric;
  const double b = ipopt.worst_objective_metric;
  EXPECT_LT(std::abs(a - b) / std::min(a, b), kBackendAgreement)
      << "nlopt " << a << " m, ipopt " << b << " m";
  std::printf("canonical robust configs: nlopt %.9g m (%lld evaluations, starts %.2e apart), "
              "ipopt %.9g m (%lld evaluations, starts %.2e apart), relative difference %.2e; "
              "%s\n",
              a, static_cast<long long>(nlopt.summary.num_evaluations),
              nlopt.summary.start_objective_spread, b,
              static_cast<long long>(ipopt.summary.num_evaluations),
              ipopt.summary.start_objective_spread, std::abs(a - b) / std::min(a, b),
              ipopt.validation->Line().c_str());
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
