// Tests of the PD baseline's gain search (tune/pd_search.h): the optimizer against the grid on the
// same criterion (|settling time - target| subject to overshoot <= max), an analytic case (a
// second-order plant under PD is the closed loop s^2 + (a + b Kd) s + b Kp, whose critically
// damped step settles at a known time), and the termination it records.
#include "tune/pd_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/input_error.h"
#include "model/problem.h"
#include "testing/iibm.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"

namespace frlq {
namespace {

// The optimizer's result may be worse than the grid's best by at most this, s: its stop test
// (PdSearchOptions::settling_tolerance_s, default 1e-5 s). The grid cannot do better than exact.
constexpr double kGridTolerance_s = 1e-5;

// The design model x/u = b/(s(s + a)) with position and velocity outputs named as the IIBM
// spec's signals.
StateSpace SecondOrderDesign(double a, double b) {
  StateSpace design = testing::LoadIibmProblem().design_models.at("rounded");
  design.A(1, 1) = -a;
  design.B(1, 0) = b;
  return design;
}

EvaluationOptions FastOptions(const Spec& spec, double servo_rate_hz) {
  EvaluationSettings settings;
  settings.servo_rate_hz = servo_rate_hz;  // 0: continuous controller, simulated at 1 ms
  EvaluationOptions options = MakeEvaluationOptions(settings, spec);
  options.compute_margins = false;
  return options;
}

Spec SearchSpec() {
  Spec spec = testing::LoadIibmProblem().spec;
  spec.phase_margin_deg_min.reset();
  spec.gain_margin_db_min.reset();
  return spec;
}

// c with (1 + c) e^{-c} = beta (the critically damped step 1 - (1 + w t) e^{-w t} enters the
// relative band beta for good at w t = c), by bisection on c in (1, 50).
double CriticalSettlingProduct(double beta) {
  double lo = 1.0, hi = 50.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((1.0 + mid) * std::exp(-mid) > beta ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

PdSearchOptions SmallGrid(PdSearchOptions options, int count) {
  options.method = PdSearchMethod::kGrid;
  options.kp_count = options.kd_count = count;
  return options;
}

TEST(PdSearchTest, AnalyticCriticallyDampedCaseIsFoundAndMeetsTheTarget) {
  const Spec spec = SearchSpec();
  const double beta = spec.settling_band_m / spec.travel_m;
  const double c = CriticalSettlingProduct(beta);
  for (const auto& [a, b, target] : {std::tuple{0.0, 9.0, 0.4}, std::tuple{25.0, 9.0, 0.4},
                                     std::tuple{5.0, 2.0, 0.25}}) {
    SCOPED_TRACE("a " + std::to_string(a) + ", b " + std::to_string(b));
    const StateSpace design = SecondOrderDesign(a, b);
    const DesignEvaluator evaluator(MakeMeasuredDesignPlant(design), design, spec,
                                    FastOptions(spec, 0.0));
    // Oracle 1: the critically damped gains settle at c / w (analytic), to the interpolation of
    // the 1 ms samples (the response's slope at the band is small: 2e-4 s is generous).
    const double w = c / target;
    const double kp = w * w / b, kd = (2.0 * w - a) / b;
    const DesignEvaluation critical = evaluator.EvaluatePd(kp, kd);
    ASSERT_TRUE(critical.step.settling_time_absolute_s.has_value());
    EXPECT_NEAR(*critical.step.settling_time_absolute_s, target, 2e-4);
    EXPECT_EQ(critical.step.overshoot_fraction, 0.0);
    // The search within bounds that contain them reaches the target to its tolerance.
    PdSearchOptions options;
    options.kp_min = 0.1 * kp, options.kp_max = 10 * kp;
    options.kd_min = 0.1 * kd, options.kd_max = 10 * kd;
    options.target_settling_s = target;
    const PdSearchResult r = SearchPdGains(evaluator, options);
    ASSERT_TRUE(r.found) << r.message;
    EXPECT_EQ(r.termination, TerminationType::kConverged) << r.message;
    EXPECT_LE(r.distance_s, options.settling_tolerance_s) << r.BriefReport();
    EXPECT_LE(r.overshoot_fraction, options.max_overshoot_fraction + 1e-11);
    // Oracle 2 (analytic): overshoot <= max means damping ratio zeta >= the zeta of that
    // overshoot, exp(-pi zeta / sqrt(1 - zeta^2)) = max (a small allowance for the sampling).
    const double zeta = (a + b * r.kd_per_m_s) / (2.0 * std::sqrt(b * r.kp_per_m));
    const double l = std::log(options.max_overshoot_fraction);
    const double zeta_min = -l / std::sqrt(M_PI * M_PI + l * l);
    EXPECT_GE(zeta, zeta_min - 1e-3) << r.BriefReport();
    EXPECT_LT(r.evaluations, 600) << r.BriefReport();
  }
}

// Property over 12 seeded random plants, targets and overshoot limits: the optimizer's result is
// never worse than the best point of a 30 x 30 grid over the same bounds, by more than its
// tolerance, and finds a candidate whenever the grid does.
TEST(PdSearchTest, OptimizerIsAtLeastAsGoodAsTheGridOnRandomPlants) {
  const Spec spec = SearchSpec();
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double overshoots[] = {0.0, 0.001, 0.01};
  for (int draw = 0; draw < 12; ++draw) {
    const double a = 50.0 * unit(rng) * unit(rng);      // 0 .. 50 1/s, mostly small
    const double b = 2.0 * std::pow(15.0, unit(rng));   // 2 .. 30
    PdSearchOptions options;
    options.target_settling_s = 0.15 + 0.65 * unit(rng);
    options.max_overshoot_fraction = overshoots[draw % 3];
    options.seed = 1 + draw;
    const double servo_rate_hz = draw % 2 == 0 ? 1000.0 : 0.0;
    SCOPED_TRACE("draw " + std::to_string(draw) + ": a " + std::to_string(a) + ", b " +
                 std::to_string(b) + ", target " + std::to_string(options.target_settling_s) +
                 ", overshoot " + std::to_string(options.max_overshoot_fraction));
    const StateSpace design = SecondOrderDesign(a, b);
    const DesignEvaluator evaluator(MakeMeasuredDesignPlant(design), design, spec,
                                    FastOptions(spec, servo_rate_hz));
    const PdSearchResult grid = SearchPdGains(evaluator, SmallGrid(options, 30));
    const PdSearchResult opt = SearchPdGains(evaluator, options);
    EXPECT_EQ(grid.termination, TerminationType::kMaxEvaluations);  // a grid never converges
    EXPECT_EQ(grid.evaluations, 900);
    if (!grid.found) continue;
    ASSERT_TRUE(opt.found) << opt.message;
    EXPECT_LE(opt.distance_s, grid.distance_s + kGridTolerance_s)
        << "grid: " << grid.BriefReport() << "\noptimizer: " << opt.BriefReport();
    EXPECT_LE(opt.overshoot_fraction, options.max_overshoot_fraction + 1e-11);
    EXPECT_EQ(opt.termination, TerminationType::kConverged) << opt.message;
    EXPECT_GE(opt.num_converged_starts, 1);
    EXPECT_TRUE(std::isfinite(opt.start_spread_log10));
  }
}

// The reference case: the problem's truth model (13 states, the belt and structure modes) with the
// bounds of configs/paper_table2.yaml; the grid there is that config's former 60 x 60 search
// (best |t_s - 0.4 s| 0.0180 s at Kp 1332 V/m, Kd 87.9 V s/m in results/paper_reproduction at
// commit 6fd4b53, recomputed here).
TEST(PdSearchTest, OptimizerBeatsTheConfigsGridOnTheTruthModel) {
  const Problem problem = testing::LoadIibmProblem();
  const Spec spec = SearchSpec();
  const StateSpace& design = problem.design_models.at("rounded");
  const DesignEvaluator evaluator(problem.truth.AssembleStateSpace(), design, spec,
                                  FastOptions(spec, 1000.0));
  PdSearchOptions options;  // the defaults are the config's bounds, target and overshoot
  const PdSearchResult grid = SearchPdGains(evaluator, SmallGrid(options, 60));
  const PdSearchResult opt = SearchPdGains(evaluator, options);
  ASSERT_TRUE(grid.found);
  EXPECT_NEAR(grid.distance_s, 0.0180, 5e-4) << grid.BriefReport();
  ASSERT_TRUE(opt.found) << opt.message;
  EXPECT_LE(opt.distance_s, grid.distance_s + kGridTolerance_s) << opt.BriefReport();
  EXPECT_EQ(opt.termination, TerminationType::kConverged) << opt.message;
  EXPECT_LT(opt.evaluations, grid.evaluations / 4) << opt.BriefReport();
}

TEST(PdSearchTest, GuardAndUnreachableTargetAreReportedAsSuch) {
  const Spec spec = SearchSpec();
  const StateSpace design = SecondOrderDesign(25.0, 9.0);
  const DesignEvaluator evaluator(MakeMeasuredDesignPlant(design), design, spec,
                                  FastOptions(spec, 1000.0));
  PdSearchOptions options;
  options.max_evaluations = 5;  // far too few: the guard stops it
  const PdSearchResult guarded = SearchPdGains(evaluator, options);
  EXPECT_EQ(guarded.termination, TerminationType::kMaxEvaluations) << guarded.message;
  EXPECT_LE(guarded.evaluations, 5);

  // Gains at most 10 V/m cannot settle this plant in 0.05 s: the closest reachable point, found
  // by a tolerance test (converged) and no worse than the grid's.
  options = PdSearchOptions();
  options.kp_min = 1.0, options.kp_max = 10.0;
  options.kd_min = 0.01, options.kd_max = 1.0;
  options.target_settling_s = 0.05;
  const PdSearchResult far = SearchPdGains(evaluator, options);
  const PdSearchResult grid = SearchPdGains(evaluator, SmallGrid(options, 30));
  ASSERT_TRUE(far.found) << far.message;
  ASSERT_TRUE(grid.found);
  EXPECT_GT(far.distance_s, 0.1);
  EXPECT_LE(far.distance_s, grid.distance_s + kGridTolerance_s) << far.BriefReport();
  EXPECT_EQ(far.termination, TerminationType::kConverged) << far.message;
  EXPECT_NE(far.message.find("not reachable"), std::string::npos) << far.message;
}

TEST(PdSearchTest, InvalidOptionsAreRefusedNamingTheField) {
  PdSearchOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.kp_max = options.kp_min;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("kp_min"), std::string::npos) << error;
  options = PdSearchOptions();
  options.settling_tolerance_s = 1.0;  // above the target
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("settling_tolerance_s"), std::string::npos) << error;
  options = SmallGrid(PdSearchOptions(), 1);
  EXPECT_FALSE(options.IsValid(&error));
  const StateSpace design = SecondOrderDesign(25.0, 9.0);
  const Spec spec = SearchSpec();
  const DesignEvaluator evaluator(MakeMeasuredDesignPlant(design), design, spec,
                                  FastOptions(spec, 1000.0));
  EXPECT_THROW(SearchPdGains(evaluator, options), ContractError);
}

}  // namespace
}  // namespace frlq
