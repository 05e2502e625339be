// Exact gradients of the tuning problem (src/tune/tuning_problem.h, issue 10 item 3).
//
// Oracles: central finite differences of TuningProblem::Evaluate (objective and every
// constraint row) at seeded random design points and three step sizes, for each objective that
// has exact gradients, the sampled (Ipopt) and the metrics (NLopt) formulations, the epigraph
// form (three truth models) and a PD design; and an Ipopt run with exact gradients against one
// with finite differences on a small problem (same optimum within 1 %). The sampled formulation
// both per sample and aggregated over constraint windows (the Ipopt default); for the windows
// also the property that a window's row is the maximum of its samples' rows, so that the
// feasible set is the per-sample one.
#include "tune/tuning_problem.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <cstdlib>
#include <random>
#include <string>

#include "core/input_error.h"
#include "model/problem.h"
#include "tune/ipopt_optimizer.h"
#include "tune/tuning_config.h"

namespace frlq {
namespace {

// Central differences of the whole tuning problem at step h (optimizer coordinates in [0, 1]):
// truncation O(h^2) plus the evaluation's noise over h. That noise is ~1e-13 of the command
// (the Riccati gain is accurate to ~1e-13 relative, and a late command sample is a sum of many
// such terms), which at h = 1e-6 is 1e-7 absolute in a row: on the late command samples, whose
// derivative is ~5e-4 while the Jacobian's largest entries are ~30-60 (the band rows), that is
// 2e-4 of the row. So each row is compared relative to its largest entry or a floor of 1e-3 of
// the Jacobian's largest entry, whichever is larger; the best of h in {1e-4, 1e-5, 1e-6} must
// agree to kGradientTolerance. The differences cannot do better than ~1e-5 on some rows: a band
// row of the PD design has 7.1e-5 at h = 1e-4 (truncation), 2.3e-5 at 1e-5 and 2e-4 at 1e-6
// (noise: 1e-13 m of y over h, divided by the 3.2 mm band), moving towards the exact value as h
// shrinks until the noise takes over. Measured worst best-step error over all cases and points:
// 2.3e-5; the median ~1e-6. (design_sensitivity_test checks the series themselves to 1e-6.)
constexpr double kGradientTolerance = 1e-4;
constexpr double kRowFloorFraction = 1e-3;
constexpr double kInfinityForTest = std::numeric_limits<double>::infinity();
// Same optimum with exact and with finite-difference gradients: the issue's 1 %.
constexpr double kOptimumAgreement = 0.01;

std::string Config(const std::string& objective, const std::string& formulation,
                   const std::string& sweep, const std::string& gradients,
                   const std::string& controller = "frlq", const std::string& window = "") {
  const std::string design =
      controller == "frlq" ? R"(design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.002, upper: 0.2, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 100.0, scale: log}
    q: {initial: 1000.0, lower: 10.0, upper: 1.0e6, scale: log}
)"
                           : R"(design:
  controller: pd
  variables:
    kp_per_m: {initial: 30.0, lower: 5.0, upper: 200.0, scale: log}
    kd_per_m_s: {initial: 1.0, lower: 0.1, upper: 5.0, scale: log}
)";
  return R"(output_directory: /tmp/frlq_tuning_problem_test
problem: problems/iibm_axis1
parameter_values: {amplifier_gain: 12.9}
)" + design + "models: {sweep: {carriage_offset_m: " +
         sweep + R"(}}
evaluation: {horizon_s: 1.0, servo_rate_hz: 1000}
objective: )" + objective +
         R"(
constraints:
  settling_time_s: spec
  overshoot_fraction_max: spec
  steady_state_error_max_m: spec
  command_limit_v: 10.0
)" + (window.empty() ? "" : "  constraint_window_s: " + window + "\n") +
         "formulation: " + formulation +
         R"(
optimizer:
  backend: )" + (formulation == "sampled" ? "ipopt" : "nlopt") +
         R"(
  seed: 3
  num_starts: 1
  max_evaluations: 4000
)" + (gradients.empty() ? "" : "  gradients: " + gradients + "\n") +
         "  ipopt: {tol: 1.0e-7, acceptable_tol: 1.0e-5, max_iter: 150}\n";
}

struct Case {
  std::string objective, formulation, sweep, controller;
  std::string window;  ///< constraints.constraint_window_s; "" = the backend's default
};

std::string ToText(const Eigen::RowVectorXd& v) {
  std::string out;
  char buffer[32];
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    std::snprintf(buffer, sizeof buffer, " %.10g", v[j]);
    out += buffer;
  }
  return out;
}

// Worst per-row relative error of the exact Jacobian [df; dg] against central differences.
double WorstRowError(TuningProblem& problem, const Eigen::VectorXd& x, double h) {
  const Eigen::Index n = x.size(), m = problem.num_constraints();
  Eigen::MatrixXd exact(1 + m, n), fd(1 + m, n);
  exact.row(0) = problem.ObjectiveGradient(x).transpose();
  exact.bottomRows(m) = problem.ConstraintJacobian(x);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd p = x, q = x;
    p[j] += h;
    q[j] -= h;
    const ProblemEvaluation ep = problem.Evaluate(p), eq = problem.Evaluate(q);
    fd(0, j) = (ep.objective - eq.objective) / (2 * h);
    fd.col(j).tail(m) = (ep.constraints - eq.constraints) / (2 * h);
  }
  EXPECT_TRUE(exact.allFinite());
  const double floor = kRowFloorFraction * std::max(fd.cwiseAbs().maxCoeff(), 1e-300);
  double worst = 0.0;
  Eigen::Index worst_row = 0;
  for (Eigen::Index i = 0; i < 1 + m; ++i) {
    const double scale = std::max({fd.row(i).cwiseAbs().maxCoeff(),
                                   exact.row(i).cwiseAbs().maxCoeff(), floor});
    const double error = (exact.row(i) - fd.row(i)).cwiseAbs().maxCoeff() / scale;
    if (error > worst) worst_row = i;
    worst = std::max(worst, error);
  }
  if (std::getenv("FRLQ_GRADIENT_DEBUG") != nullptr) {
    const Eigen::Index i = worst_row;
    std::printf("  row %ld (%s) h %.0e: error %.2e\n  exact %s\n  fd    %s\n",
                static_cast<long>(i),
                i == 0 ? "objective" : problem.ConstraintNames()[i - 1].c_str(), h, worst,
                ToText(exact.row(i)).c_str(), ToText(fd.row(i)).c_str());
  }
  return worst;
}

TEST(TuningProblemGradientsTest, EveryObjectiveAndConstraintAgreesWithFiniteDifferences) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  const Case cases[] = {
      // The sampled cases run with Ipopt: windows of kDefaultIpoptConstraintWindowS unless
      // "0" (one row per sample) or another window is given.
      {"feedback_disturbance", "sampled", "[0.0]", "frlq", "0"},
      {"feedback_disturbance", "sampled", "[0.0]", "frlq", ""},
      {"feedback_disturbance", "sampled", "[0.0]", "frlq", "0.013"},
      {"feedback_disturbance", "sampled", "[-0.2794, 0.0, 0.2794]", "frlq", "0"},  // epigraph
      {"feedback_disturbance", "sampled", "[-0.2794, 0.0, 0.2794]", "frlq", ""},
      {"forward_disturbance", "sampled", "[0.0]", "frlq", ""},
      {"tracking_error", "sampled", "[0.0]", "frlq", ""},
      {"feedback_disturbance", "metrics", "[0.0]", "frlq", ""},
      {"peak_command", "metrics", "[0.0, 0.2794]", "frlq", ""},
      {"feedback_disturbance", "sampled", "[0.0]", "pd", "0"},
      {"feedback_disturbance", "sampled", "[0.0]", "pd", ""},
      {"settling_time", "metrics", "[0.0]", "frlq", ""},
      {"settling_time", "metrics", "[-0.2794, 0.0, 0.2794]", "frlq", ""},
      {"settling_time", "metrics", "[0.0]", "pd", ""},
  };
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  for (const Case& c : cases) {
    const TuningConfig config =
        LoadTuningConfigString(
            Config(c.objective, c.formulation, c.sweep, "", c.controller, c.window), "t.yaml");
    const std::vector<TruthModel> models = BuildTruthModels(config);
    TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
    ASSERT_TRUE(tuning.HasGradients()) << tuning.gradient_method();
    EXPECT_EQ(tuning.gradient_method(), "exact");
    int checked = 0;
    for (int point = 0; point < 3; ++point) {
      Eigen::VectorXd x = tuning.initial_point();
      for (Eigen::Index j = 0; j < config.design.num_free(); ++j) x[j] = u(rng);
      const ProblemEvaluation e = tuning.Evaluate(x);
      if (!std::isfinite(e.objective) || !e.constraints.allFinite()) continue;  // unstable draw
      double best = 1.0;
      for (const double h : {1e-4, 1e-5, 1e-6}) best = std::min(best, WorstRowError(tuning, x, h));
      EXPECT_LT(best, kGradientTolerance)
          << c.objective << "/" << c.formulation << "/" << c.sweep << "/" << c.controller
          << "/window " << c.window << " point " << point;
      std::printf("gradient agreement %s/%s/%s/%s/window %s: %d rows, point %d: worst row %.2e\n",
                  c.objective.c_str(), c.formulation.c_str(), c.sweep.c_str(),
                  c.controller.c_str(), c.window.c_str(), tuning.num_constraints(), point, best);
      ++checked;
    }
    EXPECT_GE(checked, 2) << c.objective << "/" << c.formulation;
  }
}

// The settling-time objective alone, over a wider box (so that some draws do not settle within
// the 1 s horizon and take the fallback's gradient): at 16 seeded points per design the exact
// gradient against central differences at h in {1e-4, 1e-5, 1e-6}, best step within
// kGradientTolerance of the gradient's largest entry. A kink (the last sample outside the band
// changes) or a jump (a lobe touches the band) within h of a point spoils the larger steps only;
// the best-of-three tolerates that. Both branches must be visited.
TEST(TuningProblemGradientsTest, SettlingTimeGradientIsThatOfTheInterpolatedCrossing) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.02, 0.98);
  for (const char* controller : {"frlq", "pd"}) {
    const TuningConfig config = LoadTuningConfigString(
        Config("settling_time", "metrics", "[0.0]", "", controller), "t.yaml");
    TuningProblem tuning(config, BuildTruthModels(config), problem.DefaultDesignModel(),
                         problem.spec);
    ASSERT_TRUE(tuning.HasGradients()) << tuning.gradient_method();
    const double horizon_s = 1.0;  // evaluation.horizon_s in Config
    int settled = 0, unsettled = 0;
    double worst = 0.0;
    for (int point = 0; point < 16; ++point) {
      Eigen::VectorXd x = tuning.initial_point();
      for (Eigen::Index j = 0; j < config.design.num_free(); ++j) x[j] = u(rng);
      const double f = tuning.Evaluate(x).objective;
      if (!std::isfinite(f)) continue;  // unstable draw
      const Eigen::VectorXd exact = tuning.ObjectiveGradient(x);
      ASSERT_TRUE(exact.allFinite()) << controller << " point " << point;
      double best = kInfinityForTest;
      for (const double h : {1e-4, 1e-5, 1e-6}) {
        Eigen::VectorXd fd(x.size());
        for (Eigen::Index j = 0; j < x.size(); ++j) {
          Eigen::VectorXd p = x, q = x;
          p[j] += h;
          q[j] -= h;
          fd[j] = (tuning.Evaluate(p).objective - tuning.Evaluate(q).objective) / (2 * h);
        }
        const double scale = std::max({exact.cwiseAbs().maxCoeff(), fd.cwiseAbs().maxCoeff(),
                                       1e-300});
        best = std::min(best, (exact - fd).cwiseAbs().maxCoeff() / scale);
      }
      EXPECT_LT(best, kGradientTolerance) << controller << " point " << point;
      worst = std::max(worst, best);
      (f * tuning.objective_reference() > horizon_s ? unsettled : settled)++;
    }
    EXPECT_GE(settled, 4) << controller;
    std::printf("settling-time gradient %s: %d settled, %d not settled (fallback), worst "
                "best-step error %.2e\n",
                controller, settled, unsettled, worst);
  }
}

// The window rows against the per-sample rows of the same problem at 20 seeded random points:
// every window row is exactly the maximum of its samples' rows (the same doubles, so ==), the
// steady-state, margin and epigraph rows are untouched, and the largest row (feasibility) is the
// same. Row counts: ceil(samples / window) per signal.
// EvaluateOnEveryModel synthesizes the FRLQ controller once for all truth models: on every
// model it must give DesignEvaluator::Evaluate's values bit for bit (the oracle: an evaluator
// built as TuningProblem builds its fast ones), at 20 seeded points over the whole box, on three
// models (carriage positions) of a sampled problem with margins.
TEST(TuningProblemSharedSynthesisTest, EveryModelGetsEvaluatesValuesExactly) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  const TuningConfig config = LoadTuningConfigString(
      Config("feedback_disturbance", "sampled", "[-0.2794, 0.0, 0.2794]", ""), "t.yaml");
  const std::vector<TruthModel> models = BuildTruthModels(config);
  ASSERT_EQ(models.size(), 3u);
  TuningProblem tuning(config, models, problem.DefaultDesignModel(), problem.spec);
  EvaluationOptions fast = MakeEvaluationOptions(config, problem.spec);
  fast.compute_margins = true;  // the spec sets margin minima
  fast.record_time_series = true;
  fast.record_poles = false;
  std::vector<std::unique_ptr<DesignEvaluator>> oracles;
  for (const TruthModel& m : models) {
    oracles.push_back(
        std::make_unique<DesignEvaluator>(m.plant, problem.DefaultDesignModel(), problem.spec, fast));
  }
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int evaluated = 0;
  for (int point = 0; point < 20; ++point) {
    Eigen::VectorXd x(config.design.num_free());
    for (Eigen::Index j = 0; j < x.size(); ++j) x[j] = u(rng);
    const std::vector<DesignEvaluation> shared = tuning.EvaluateOnEveryModel(x);
    ASSERT_EQ(shared.size(), models.size());
    for (std::size_t i = 0; i < models.size(); ++i) {
      const DesignEvaluation own = oracles[i]->Evaluate(config.design.ToWeights(x));
      const DesignEvaluation& e = shared[i];
      ASSERT_EQ(e.status, own.status) << "point " << point << " model " << i;
      EXPECT_EQ(e.message, own.message);
      EXPECT_EQ(e.controller_kind, own.controller_kind);
      EXPECT_EQ(e.K, own.K);
      if (!own.evaluated()) continue;
      ++evaluated;
      EXPECT_EQ(e.position_m, own.position_m);
      EXPECT_EQ(e.command, own.command);
      EXPECT_EQ(e.step.settling_time_absolute_s, own.step.settling_time_absolute_s);
      EXPECT_EQ(e.step.peak_input, own.step.peak_input);
      EXPECT_EQ(e.position_disturbance_response_m, own.position_disturbance_response_m);
      ASSERT_EQ(e.margins.has_value(), own.margins.has_value());
      if (own.margins) {
        EXPECT_EQ(e.margins->phase_margin_deg, own.margins->phase_margin_deg);
        EXPECT_EQ(e.margins->gain_margin_db, own.margins->gain_margin_db);
      }
    }
  }
  EXPECT_GE(evaluated, 30);  // most of the 60 (point, model) pairs are stable designs
}

TEST(TuningProblemWindowsTest, EveryWindowRowIsTheMaximumOfItsSamplesRows) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  const std::string sweep = "[-0.2794, 0.2794]";
  for (const char* window : {"0.1", "0.037"}) {
    const TuningConfig per_sample = LoadTuningConfigString(
        Config("feedback_disturbance", "sampled", sweep, "", "frlq", "0"), "t.yaml");
    const TuningConfig windowed = LoadTuningConfigString(
        Config("feedback_disturbance", "sampled", sweep, "", "frlq", window), "t.yaml");
    const std::vector<TruthModel> models = BuildTruthModels(per_sample);
    TuningProblem a(per_sample, models, problem.DefaultDesignModel(), problem.spec);
    TuningProblem b(windowed, models, problem.DefaultDesignModel(), problem.spec);
    // 1.0 s at 1 kHz: 1001 samples, 501 from the settling time (0.5 s) on; the window in samples.
    const int w = static_cast<int>(std::lround(std::stod(window) / 1e-3));
    const int N = 1001, S = 501;
    const auto windows = [w](int count) { return (count + w - 1) / w; };
    const int margin_rows = (per_sample.constraints.phase_margin_deg_min ? 1 : 0) +
                            (per_sample.constraints.gain_margin_db_min ? 1 : 0);
    const int per_model_a = N + 2 * S + 1 + 2 * N + margin_rows;
    const int per_model_b = windows(N) + 2 * windows(S) + 1 + 2 * windows(N) + margin_rows;
    ASSERT_EQ(a.num_constraints(), 2 * per_model_a + 2);  // + the two epigraph rows
    ASSERT_EQ(b.num_constraints(), 2 * per_model_b + 2);
    ASSERT_EQ(b.ConstraintNames().size(), static_cast<std::size_t>(b.num_constraints()));
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int compared = 0;
    for (int point = 0; point < 20; ++point) {
      Eigen::VectorXd x = a.initial_point();
      for (Eigen::Index j = 0; j < x.size(); ++j) x[j] = u(rng) * a.upper_bounds()[j];
      const ProblemEvaluation ea = a.Evaluate(x), eb = b.Evaluate(x);
      ASSERT_EQ(ea.objective, eb.objective);
      if (!ea.constraints.allFinite()) {
        EXPECT_FALSE(eb.constraints.allFinite());
        continue;
      }
      int ra = 0, rb = 0;
      const auto window_max = [&](int count, int stride_rows, int offset) {
        // Rows of one signal: count samples, stride_rows rows per sample (1 or 2 interleaved).
        for (int s0 = 0; s0 < count; s0 += w) {
          double m = -std::numeric_limits<double>::infinity();
          for (int s1 = s0; s1 < std::min(s0 + w, count); ++s1) {
            m = std::max(m, ea.constraints[ra + s1 * stride_rows + offset]);
          }
          EXPECT_EQ(eb.constraints[rb], m) << "window " << window << " row " << rb;
          rb += stride_rows;
        }
      };
      for (int model = 0; model < 2; ++model) {
        window_max(N, 1, 0);  // overshoot
        ra += N;
        // Band: per sample upper, lower interleaved; per window upper, lower interleaved.
        const int band_b = rb;
        window_max(S, 2, 0);
        rb = band_b + 1;
        window_max(S, 2, 1);
        rb = band_b + 2 * windows(S);
        ra += 2 * S;
        EXPECT_EQ(eb.constraints[rb++], ea.constraints[ra++]);  // steady-state error
        const int command_b = rb;
        window_max(N, 2, 0);
        rb = command_b + 1;
        window_max(N, 2, 1);
        rb = command_b + 2 * windows(N);
        ra += 2 * N;
        for (int k = 0; k < margin_rows; ++k) {
          EXPECT_EQ(eb.constraints[rb++], ea.constraints[ra++]);  // margins
        }
      }
      ASSERT_EQ(rb, b.num_constraints() - 2);
      ASSERT_EQ(ra, a.num_constraints() - 2);
      EXPECT_EQ(eb.constraints.tail(2), ea.constraints.tail(2));  // epigraph
      EXPECT_EQ(eb.constraints.maxCoeff(), ea.constraints.maxCoeff());
      ++compared;
    }
    EXPECT_GE(compared, 10) << "window " << window;
    std::printf("window %s s: %d rows instead of %d, %d points compared\n", window,
                b.num_constraints(), a.num_constraints(), compared);
  }
}

TEST(TuningProblemGradientsTest, OptionSelectsTheMethodAndRefusesUnsupportedExact) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  const TuningConfig fd = LoadTuningConfigString(
      Config("feedback_disturbance", "sampled", "[0.0]", "finite_difference"), "t.yaml");
  EXPECT_EQ(fd.gradients, GradientMethod::kFiniteDifference);
  TuningProblem fd_problem(fd, BuildTruthModels(fd), problem.DefaultDesignModel(), problem.spec);
  EXPECT_FALSE(fd_problem.HasGradients());
  // A free integral_weight has no exact gradient: the default falls back (and says so), an
  // explicit `exact` is refused at load time naming the key. Every objective has them.
  const auto with_integral = [](std::string text) {
    const std::string q = "    q: {initial: 1000.0, lower: 10.0, upper: 1.0e6, scale: log}\n";
    return text.replace(text.find(q), q.size(),
                        q + "    integral_weight: {initial: 1.0, lower: 0.0, upper: 10.0, "
                            "scale: linear}\n");
  };
  const TuningConfig fallback = LoadTuningConfigString(
      with_integral(Config("feedback_disturbance", "metrics", "[0.0]", "")), "t.yaml");
  TuningProblem fallback_problem(fallback, BuildTruthModels(fallback),
                                 problem.DefaultDesignModel(), problem.spec);
  EXPECT_FALSE(fallback_problem.HasGradients());
  EXPECT_NE(fallback_problem.gradient_method().find("finite_difference (integral_weight"),
            std::string::npos)
      << fallback_problem.gradient_method();
  const TuningConfig settling =
      LoadTuningConfigString(Config("settling_time", "metrics", "[0.0]", "exact"), "t.yaml");
  EXPECT_TRUE(TuningProblem(settling, BuildTruthModels(settling), problem.DefaultDesignModel(),
                            problem.spec)
                  .HasGradients());
  try {
    LoadTuningConfigString(with_integral(Config("feedback_disturbance", "metrics", "[0.0]",
                                                "exact")),
                           "t.yaml");
    ADD_FAILURE() << "exact gradients for a free integral_weight accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gradients"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadTuningConfigString(Config("feedback_disturbance", "sampled", "[0.0]", "adjoint"),
                                      "t.yaml"),
               InputError);
}

TEST(TuningProblemGradientsTest, IpoptReachesTheSameOptimumWithExactAndFiniteDifferences) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  double optimum[2];
  std::int64_t evaluations[2];
  int index = 0;
  for (const char* gradients : {"exact", "finite_difference"}) {
    const TuningConfig config =
        LoadTuningConfigString(Config("feedback_disturbance", "sampled", "[0.0]", gradients),
                               "t.yaml");
    TuningProblem tuning(config, BuildTruthModels(config), problem.DefaultDesignModel(),
                         problem.spec);
    IpoptOptimizer optimizer(config.optimizer, config.ipopt);
    const OptimizationSummary summary = optimizer.Minimize(tuning);
    ASSERT_TRUE(summary.feasible) << summary.FullReport();
    EXPECT_EQ(summary.termination, TerminationType::kConverged) << summary.FullReport();
    EXPECT_NE(summary.algorithm.find(index == 0 ? "exact gradients" : "finite-difference"),
              std::string::npos)
        << summary.algorithm;
    optimum[index] = summary.objective * tuning.objective_reference();
    evaluations[index] = summary.num_evaluations;
    ++index;
  }
  const double relative = std::abs(optimum[0] - optimum[1]) / std::min(optimum[0], optimum[1]);
  EXPECT_LT(relative, kOptimumAgreement) << optimum[0] << " vs " << optimum[1];
  std::printf("ipopt optimum exact %.9g m (%lld evaluations), finite differences %.9g m (%lld "
              "evaluations), relative difference %.2e\n",
              optimum[0], static_cast<long long>(evaluations[0]), optimum[1],
              static_cast<long long>(evaluations[1]), relative);
}

// Settling time with Ipopt: the exact gradient is used (the algorithm says so) and gives the
// finite-difference run's design within 1 %. Neither convergence nor fewer evaluations is
// asserted (measured: 1281 against 1433 evaluations, 0.347926 s against 0.347958 s):
// the optimum sits where a lobe of the response touches the band (the objective jumps), so
// both runs usually stop on max_iter, and the summary says so.
TEST(TuningProblemGradientsTest, IpoptUsesTheSettlingTimeGradient) {
  const Problem problem = LoadProblem("problems/iibm_axis1");
  double optimum[2];
  std::int64_t evaluations[2];
  int index = 0;
  for (const char* gradients : {"exact", "finite_difference"}) {
    const TuningConfig config = LoadTuningConfigString(
        Config("settling_time", "sampled", "[0.0]", gradients), "t.yaml");
    TuningProblem tuning(config, BuildTruthModels(config), problem.DefaultDesignModel(),
                         problem.spec);
    ASSERT_EQ(tuning.HasGradients(), index == 0);
    IpoptOptimizer optimizer(config.optimizer, config.ipopt);
    const OptimizationSummary summary = optimizer.Minimize(tuning);
    ASSERT_TRUE(summary.feasible) << summary.FullReport();
    EXPECT_NE(summary.algorithm.find(index == 0 ? "exact gradients" : "finite-difference"),
              std::string::npos)
        << summary.algorithm;
    optimum[index] = summary.objective * tuning.objective_reference();
    evaluations[index] = summary.num_evaluations;
    std::printf("ipopt settling time, %s gradients: %.6f s, %lld evaluations, %s\n", gradients,
                optimum[index], static_cast<long long>(summary.num_evaluations),
                ToString(summary.termination));
    ++index;
  }
  const double relative = std::abs(optimum[0] - optimum[1]) / std::min(optimum[0], optimum[1]);
  EXPECT_LT(relative, kOptimumAgreement) << optimum[0] << " vs " << optimum[1];
  std::printf("ipopt settling time: exact %lld evaluations, finite differences %lld, relative "
              "difference %.2e\n",
              static_cast<long long>(evaluations[0]), static_cast<long long>(evaluations[1]),
              relative);
}

}  // namespace
}  // namespace frlq
