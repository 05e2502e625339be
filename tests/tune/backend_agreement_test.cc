// The two backends on the canonical first-order and robust configs themselves (issue 10 item 4):
// configs/tune_iibm_frlq.yaml (NLopt) and configs/tune_iibm_frlq_ipopt.yaml (Ipopt, the same
// problem) converge, by their tolerance tests, to the same optimum within 1 %, and the NLopt
// robust config does so on several optimizer seeds (replacement starts, SLSQP). The configs'
// paths are relative to the source root: run from there (ctest does). Measured 2026-12-18 on the
// shared 2-core VM, one core: NLopt SLSQP 0.06-0.16 s (first-order) and 0.18-1.0 s (robust) of
// optimizer, Ipopt 0.4-0.6 s (1.1-2.3 s on some seeds); tests/tune/tuning_test.cc has the quick
// variant on a one-model problem.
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
  // NLopt's starts (SLSQP from the initial and random points, a failed one replaced: the
  // config's replacement_starts) both converge; their spread is printed. The result is the best
  // converged start, which is what must agree with Ipopt.
  EXPECT_EQ(nlopt.summary.num_converged_starts,
            static_cast<int>(nlopt.summary.starts.size()) - nlopt.summary.num_replacement_starts)
      << nlopt.summary.FullReport();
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
  // Ipopt's starts all converge with seed 1 (2 of 2 for optimizer seeds 1-7 and 10; with 8 and
  // 9 one start ends infeasible, measured 2026-12-18). NLopt's: as many converged as planned
  // starts (a start that ended infeasible is replaced; RobustNLoptConfigConvergesOnEverySeed).
  EXPECT_EQ(ipopt.summary.num_converged_starts, static_cast<int>(ipopt.summary.starts.size()))
      << ipopt.summary.FullReport();
  EXPECT_EQ(nlopt.summary.num_converged_starts,
            static_cast<int>(nlopt.summary.starts.size()) - nlopt.summary.num_replacement_starts)
      << nlopt.summary.FullReport();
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

// The NLopt robust config on optimizer seeds that used to fail or that need replacement starts
// (issue 10 items 4, 6): with ISRES (300 evaluations) + COBYLA, seeds 3, 5, 7, 13, 15-17 and 19
// ended one start at COBYLA's local minimum of the constraint violation (0.092, the command
// limit with beta/alpha at its upper bound) and seed 9 both, the run infeasible; with SLSQP from
// random starts, seeds 4 and 19 ended 1 and 3 starts infeasible at a5c54af, and seed 4 five of
// six at 0a45d20 (violations 0.2-21: SLSQP stuck near a far start). On each seed here every run
// must end converged with a feasible best point (a converged start; the failed ones replaced and
// reported as they ended) within 1 % of Ipopt's optimum (measured 2026-12-18: within 2.2e-7 on
// seeds 1-20), and the feasible starts' optima within 1 % of each other. Validation draws are
// skipped (the yield is a property of the design, checked above).
TEST(BackendAgreementLongTest, RobustNLoptConfigConvergesOnEverySeed) {
  TuningConfig ipopt_config = LoadTuningConfig(std::string(FRLQ_SOURCE_DIR) +
                                               "/configs/tune_iibm_frlq_robust_ipopt.yaml");
  ipopt_config.models.validation_sample_count = 0;
  const TuningOutcome ipopt = RunTuning(ipopt_config);
  ASSERT_EQ(ipopt.status, TuningStatus::kSpecMet) << ipopt.summary.FullReport();
  TuningConfig config =
      LoadTuningConfig(std::string(FRLQ_SOURCE_DIR) + "/configs/tune_iibm_frlq_robust.yaml");
  config.models.validation_sample_count = 0;
  ASSERT_GT(config.optimizer.replacement_starts, 0);
  for (const std::uint64_t seed : {1u, 4u, 9u, 19u}) {
    config.optimizer.seed = seed;
    const TuningOutcome nlopt = RunTuning(config);
    const OptimizationSummary& s = nlopt.summary;
    ASSERT_EQ(nlopt.status, TuningStatus::kSpecMet) << "seed " << seed << "\n" << s.FullReport();
    EXPECT_EQ(s.termination, TerminationType::kConverged) << s.FullReport();
    EXPECT_TRUE(s.feasible);
    EXPECT_GE(s.num_converged_starts, 1) << s.FullReport();
    EXPECT_EQ(s.starts[s.best_start].termination, TerminationType::kConverged) << s.FullReport();
    EXPECT_LT(s.start_objective_spread, kBackendAgreement) << s.FullReport();
    const double a = nlopt.worst_objective_metric;
    const double b = ipopt.worst_objective_metric;
    EXPECT_LT(std::abs(a - b) / std::min(a, b), kBackendAgreement)
        << "seed " << seed << ": nlopt " << a << " m, ipopt " << b << " m";
    std::printf("robust nlopt seed %llu: %d of %zu starts converged (%d replacements), %.9g m, "
                "%.2e from ipopt, optimizer %.3f s\n",
                static_cast<unsigned long long>(seed), s.num_converged_starts, s.starts.size(),
                s.num_replacement_starts, a, std::abs(a - b) / std::min(a, b), s.wall_time_s);
  }
}

}  // namespace
}  // namespace frlq
