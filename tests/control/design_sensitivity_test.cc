// Tests of the exact design-evaluation derivatives (src/control/design_sensitivity.h).
//
// Oracles: central finite differences of DesignEvaluator::Evaluate / EvaluatePd on the IIBM
// 13-state truth model, in the sampled-data mode (ZOH and Tustin controller) and the
// continuous-controller mode, at 6 seeded random designs, in every weight parameter (α, β, q,
// r) and both PD gains, at three relative step sizes: the step response and command at every
// sample, the two disturbance amplitudes, the phase and gain margins and the active-sample
// metrics; the discretization tangent against differences of DiscretizeController; the value
// returned equals Evaluate's.
#include "control/design_sensitivity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "control/problem_settings.h"
#include "testing/iibm.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Central differences of the whole evaluation at relative step h: O(h^2) truncation plus the
// rounding of a 1501-sample propagation (~1e-13 of the travel) over h. The best of
// h in {1e-3, 1e-4, 1e-5} must agree to 1e-6 relative for the time series and amplitudes; the
// margins, whose crossover the evaluator refines to 1e-10 relative frequency and whose frequency
// slope is a difference of the exact loop, to 1e-5.
constexpr double kSeriesTolerance = 1e-6;
constexpr double kMarginTolerance = 1e-5;

double RelativeError(const VectorXd& a, const VectorXd& b, double floor) {
  return (a - b).norm() / std::max({b.norm(), a.norm(), floor});
}

struct Fd {
  VectorXd y, u, metrics;  // metrics: [pos dist, fwd dist, pm, gm, overshoot, peak u, env, sse]
};

Fd Pack(const DesignEvaluation& e) {
  Fd f;
  f.y = e.position_m;
  f.u = e.command;
  f.metrics.resize(8);
  f.metrics << e.position_disturbance_response_m, e.forward_disturbance_response_m,
      e.margins->phase_margin_deg, e.margins->gain_margin_db, e.step.overshoot_fraction,
      e.step.peak_input, e.settling_envelope_m, e.step.steady_state_error;
  return f;
}

VectorXd SensitivityMetrics(const DesignSensitivity& s, Eigen::Index j) {
  VectorXd m(8);
  m << s.d_position_disturbance_response_m[j], s.d_forward_disturbance_response_m[j],
      s.d_phase_margin_deg[j], s.d_gain_margin_db[j], s.d_overshoot_fraction[j],
      s.d_peak_input[j], s.d_settling_envelope_m[j], s.d_steady_state_error[j];
  return m;
}

const char* const kMetricNames[] = {"position disturbance", "forward disturbance", "phase margin",
                                    "gain margin",          "overshoot",           "peak command",
                                    "settling envelope",    "steady-state error"};

// Compares the sensitivity column j with central differences of `evaluate` along its parameter.
void ExpectAgreement(const DesignSensitivity& s, Eigen::Index j,
                     const std::function<DesignEvaluation(double)>& evaluate, double scale,
                     const std::string& label) {
  double best_y = 1.0, best_u = 1.0;
  VectorXd best_metric = VectorXd::Ones(8);
  for (const double rel : {1e-3, 1e-4, 1e-5}) {
    const double h = rel * scale;
    const DesignEvaluation plus = evaluate(h), minus = evaluate(-h);
    ASSERT_TRUE(plus.evaluated() && minus.evaluated()) << label;
    const Fd p = Pack(plus), m = Pack(minus);
    const VectorXd fy = (p.y - m.y) / (2 * h), fu = (p.u - m.u) / (2 * h);
    const VectorXd fm = (p.metrics - m.metrics) / (2 * h);
    best_y = std::min(best_y, RelativeError(s.d_position.col(j), fy, 1e-12));
    best_u = std::min(best_u, RelativeError(s.d_command.col(j), fu, 1e-12));
    const VectorXd sm = SensitivityMetrics(s, j);
    for (int i = 0; i < 8; ++i) {
      const double err = std::abs(sm[i] - fm[i]) /
                         std::max({std::abs(fm[i]), std::abs(sm[i]), 1e-9});
      best_metric[i] = std::min(best_metric[i], err);
    }
  }
  std::printf("%-24s y %.1e u %.1e | dist %.1e %.1e | pm %.1e gm %.1e | os %.1e pk %.1e env %.1e "
              "sse %.1e\n",
              label.c_str(), best_y, best_u, best_metric[0], best_metric[1], best_metric[2],
              best_metric[3], best_metric[4], best_metric[5], best_metric[6], best_metric[7]);
  EXPECT_LT(best_y, kSeriesTolerance) << label << ": position series";
  EXPECT_LT(best_u, kSeriesTolerance) << label << ": command series";
  for (int i = 0; i < 8; ++i) {
    const double tol = (i == 2 || i == 3) ? kMarginTolerance : kSeriesTolerance;
    EXPECT_LT(best_metric[i], tol) << label << ": " << kMetricNames[i];
  }
}

class DesignSensitivityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { problem_ = new Problem(testing::LoadIibmProblem()); }
  static void TearDownTestSuite() {
    delete problem_;
    problem_ = nullptr;
  }
  static Problem* problem_;

  EvaluationOptions Options(ControllerImplementation implementation,
                            ControllerDiscretization discretization) const {
    EvaluationOptions o = WithProblemSettings(EvaluationOptions{}, problem_->spec);
    o.implementation = implementation;
    o.discretization = discretization;
    o.record_time_series = true;
    o.compute_margins = true;
    o.horizon_s = 1.0;
    return o;
  }
};
Problem* DesignSensitivityTest::problem_ = nullptr;

TEST_F(DesignSensitivityTest, FrlqAgreesWithCentralDifferencesInEveryMode) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  const StateSpace model = problem_->DefaultDesignModel();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const struct {
    ControllerImplementation implementation;
    ControllerDiscretization discretization;
    const char* name;
  } modes[] = {
      {ControllerImplementation::kSampledData, ControllerDiscretization::kZeroOrderHold, "zoh"},
      {ControllerImplementation::kSampledData, ControllerDiscretization::kTustin, "tustin"},
      {ControllerImplementation::kContinuous, ControllerDiscretization::kZeroOrderHold,
       "continuous"},
  };
  for (const auto& mode : modes) {
    const DesignEvaluator evaluator(truth, model, problem_->spec,
                                    Options(mode.implementation, mode.discretization));
    for (int draw = 0; draw < 2; ++draw) {
      const double alpha = 0.005 * std::pow(10.0, u(rng));          // 5-50 ms
      const double beta = alpha * 3.0 * std::pow(10.0, u(rng));     // 3-30 alpha
      const double q = 100.0 * std::pow(10.0, 2.0 * u(rng));        // 1e2-1e4
      const FrlqWeights w = MakePaperWeights(alpha, beta, 1.0, q);
      std::vector<std::function<double&(FrlqWeights&)>> refs = {
          [](FrlqWeights& x) -> double& {
            return std::get<FirstOrderWeightSection>(x.input.sections[0]).alpha_s;
          },
          [](FrlqWeights& x) -> double& {
            return std::get<FirstOrderWeightSection>(x.input.sections[0]).beta_s;
          },
          [](FrlqWeights& x) -> double& { return x.output.q; },
          [](FrlqWeights& x) -> double& { return x.input.r; },
      };
      const char* names[] = {"alpha", "beta", "q", "r"};
      std::vector<FrlqWeights> directions;
      for (auto& ref : refs) {
        FrlqWeights d = ZeroWeightDirection(w);
        ref(d) = 1.0;
        directions.push_back(d);
      }
      const DesignSensitivity s = EvaluateFrlqSensitivity(evaluator, w, directions);
      ASSERT_TRUE(s.ok) << s.message;
      const DesignEvaluation direct = evaluator.Evaluate(w);
      ASSERT_EQ(s.value.position_m.size(), direct.position_m.size());
      EXPECT_EQ((s.value.position_m - direct.position_m).cwiseAbs().maxCoeff(), 0.0);
      ASSERT_TRUE(s.value.margins.has_value());
      for (std::size_t j = 0; j < refs.size(); ++j) {
        FrlqWeights copy = w;
        const double value = refs[j](copy);
        ExpectAgreement(
            s, static_cast<Eigen::Index>(j),
            [&](double h) {
              FrlqWeights x = w;
              refs[j](x) += h;
              return evaluator.Evaluate(x);
            },
            value, std::string(mode.name) + " draw " + std::to_string(draw) + " " + names[j]);
      }
    }
  }
}

TEST_F(DesignSensitivityTest, PdAgreesWithCentralDifferences) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  const DesignEvaluator evaluator(
      truth, problem_->DefaultDesignModel(), problem_->spec,
      Options(ControllerImplementation::kSampledData, ControllerDiscretization::kZeroOrderHold));
  const PdGains gains{20.0, 0.8};
  const DesignSensitivity s = EvaluatePdSensitivity(evaluator, gains, {{1.0, 0.0}, {0.0, 1.0}});
  ASSERT_TRUE(s.ok) << s.message;
  ExpectAgreement(
      s, 0, [&](double h) { return evaluator.EvaluatePd(gains.kp_per_m + h, gains.kd_per_m_s); },
      gains.kp_per_m, "pd kp");
  ExpectAgreement(
      s, 1, [&](double h) { return evaluator.EvaluatePd(gains.kp_per_m, gains.kd_per_m_s + h); },
      gains.kd_per_m_s, "pd kd");
}

TEST(DiscretizeControllerTangentTest, AgreesWithDifferencesOfTheDiscretization) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const ControllerDiscretization method :
       {ControllerDiscretization::kZeroOrderHold, ControllerDiscretization::kTustin}) {
    for (int draw = 0; draw < 20; ++draw) {
      const auto random = [&](int r, int c, double scale) {
        MatrixXd M(r, c);
        for (int i = 0; i < M.size(); ++i) M(i) = scale * normal(rng);
        return M;
      };
      const int nc = 1 + draw % 3;
      StateSpace c = MakeStateSpace(random(nc, nc, 30.0), random(nc, 3, 10.0),
                                    random(1, nc, 1.0), random(1, 3, 1.0));
      const StateSpaceTangent t{random(nc, nc, 30.0), random(nc, 3, 10.0), random(1, nc, 1.0),
                                random(1, 3, 1.0)};
      const StateSpaceTangent d = DiscretizeControllerTangent(c, t, 1000.0, method);
      const double h = 1e-5;
      StateSpace p = c, m = c;
      p.A += h * t.dA, p.B += h * t.dB, p.C += h * t.dC, p.D += h * t.dD;
      m.A -= h * t.dA, m.B -= h * t.dB, m.C -= h * t.dC, m.D -= h * t.dD;
      const StateSpace dp = DiscretizeController(p, 1000.0, method);
      const StateSpace dm = DiscretizeController(m, 1000.0, method);
      const auto close = [&](const MatrixXd& exact, const MatrixXd& plus, const MatrixXd& minus) {
        const MatrixXd fd = (plus - minus) / (2 * h);
        return (exact - fd).norm() / std::max(fd.norm(), 1e-12);
      };
      EXPECT_LT(close(d.dA, dp.A, dm.A), 1e-7) << draw;
      EXPECT_LT(close(d.dB, dp.B, dm.B), 1e-7) << draw;
      EXPECT_LT(close(d.dC, dp.C, dm.C), 1e-7) << draw;
      EXPECT_LT(close(d.dD, dp.D, dm.D), 1e-7) << draw;
    }
  }
}

}  // namespace
}  // namespace frlq
