// Tests of the FRLQ synthesis derivatives (src/control/frlq_sensitivity.h).
//
// Oracles: the closed-form derivative of the first-order weight's realization; central finite
// differences of SynthesizeFrlq (gain and controller matrices) and of InputWeight::Realization()
// on 20 seeded random weight sets (first-order section, optional peak/notch section, optional
// integral action, r), in every parameter, at three relative step sizes.
#include "control/frlq_sensitivity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <variant>

#include "core/input_error.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;

// Closed form against the product-rule code: exact formulas, rounding only.
constexpr double kAnalyticTolerance = 1e-13;
// Central differences of the whole synthesis at relative step h: O(h^2) truncation plus the
// Riccati solver's rounding (~1e-14 relative) over h. The best of h in {1e-3, 1e-4, 1e-5} must
// agree to 1e-7 relative (measured worst ~1e-9); every step to 1e-4.
constexpr double kBestStepTolerance = 1e-7;
constexpr double kEveryStepTolerance = 1e-4;

double RelativeError(const MatrixXd& a, const MatrixXd& b) {
  const double scale = std::max(b.norm(), 1e-300);
  return (a - b).norm() / scale;
}

// One scalar parameter of the weights: its value and a setter.
struct Parameter {
  std::string name;
  std::function<double&(FrlqWeights&)> ref;
};

std::vector<Parameter> ParametersOf(const FrlqWeights& w) {
  std::vector<Parameter> out;
  out.push_back({"r", [](FrlqWeights& x) -> double& { return x.input.r; }});
  out.push_back({"q", [](FrlqWeights& x) -> double& { return x.output.q; }});
  if (w.output.has_integral_action()) {
    out.push_back(
        {"integral_weight", [](FrlqWeights& x) -> double& { return x.output.integral_weight; }});
  }
  for (std::size_t i = 0; i < w.input.sections.size(); ++i) {
    const std::string p = "sections[" + std::to_string(i) + "].";
    if (std::holds_alternative<FirstOrderWeightSection>(w.input.sections[i])) {
      out.push_back({p + "alpha_s", [i](FrlqWeights& x) -> double& {
                       return std::get<FirstOrderWeightSection>(x.input.sections[i]).alpha_s;
                     }});
      out.push_back({p + "beta_s", [i](FrlqWeights& x) -> double& {
                       return std::get<FirstOrderWeightSection>(x.input.sections[i]).beta_s;
                     }});
    } else {
      out.push_back({p + "frequency_rad_s", [i](FrlqWeights& x) -> double& {
                       return std::get<SecondOrderWeightSection>(x.input.sections[i])
                           .frequency_rad_s;
                     }});
      out.push_back({p + "numerator_damping", [i](FrlqWeights& x) -> double& {
                       return std::get<SecondOrderWeightSection>(x.input.sections[i])
                           .numerator_damping;
                     }});
      out.push_back({p + "denominator_damping", [i](FrlqWeights& x) -> double& {
                       return std::get<SecondOrderWeightSection>(x.input.sections[i])
                           .denominator_damping;
                     }});
    }
  }
  return out;
}

FrlqWeights DrawWeights(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto log_uniform = [&](double lo, double hi) {
    return lo * std::pow(hi / lo, u(rng));
  };
  FrlqWeights w;
  const double alpha = log_uniform(0.003, 0.1);
  w.input.sections = {FirstOrderWeightSection{alpha, alpha * log_uniform(1.5, 50.0)}};
  w.input.r = log_uniform(0.5, 2.0);
  w.output.q = log_uniform(10.0, 1e5);
  if (u(rng) < 0.4) {
    w.input.sections.push_back(u(rng) < 0.5 ? MakePeakSection(log_uniform(10.0, 100.0),
                                                               log_uniform(2.0, 20.0), 0.05)
                                            : MakeNotchSection(log_uniform(10.0, 100.0),
                                                               log_uniform(0.1, 0.5), 0.3));
  }
  if (u(rng) < 0.3) w.output.integral_weight = log_uniform(1.0, 1e3);
  return w;
}

TEST(FrlqSensitivityTest, FirstOrderRealizationClosedForm) {
  // (β s + 1)/(α s + 1) r: Aw = -1/α, Cw = r (α - β)/α², Dw = r β/α.
  FrlqWeights w = MakePaperWeights(0.02, 0.2, 1.3, 1000.0);
  FrlqWeights d = ZeroWeightDirection(w);
  std::get<FirstOrderWeightSection>(d.input.sections[0]).alpha_s = 1.0;
  const StateSpaceTangent t = InputWeightRealizationTangent(w.input, d.input);
  const double a = 0.02, b = 0.2, r = 1.3;
  EXPECT_NEAR(t.dA(0, 0), 1.0 / (a * a), kAnalyticTolerance / (a * a));
  EXPECT_NEAR(t.dC(0, 0), r * (1.0 / (a * a) - 2.0 * (a - b) / (a * a * a)),
              kAnalyticTolerance * r / (a * a * a));
  EXPECT_NEAR(t.dD(0, 0), -r * b / (a * a), kAnalyticTolerance * r * b / (a * a));
  d = ZeroWeightDirection(w);
  d.input.r = 1.0;
  const StateSpaceTangent tr = InputWeightRealizationTangent(w.input, d.input);
  EXPECT_NEAR(tr.dD(0, 0), b / a, kAnalyticTolerance * b / a);
  EXPECT_EQ(tr.dA(0, 0), 0.0);
}

TEST(FrlqSensitivityTest, AgreesWithCentralDifferencesOfTheSynthesis) {
  const StateSpace model = MakePaperDesignModel();
  std::mt19937_64 rng(1217);
  int checked = 0;
  for (int draw = 0; draw < 20; ++draw) {
    const FrlqWeights w = DrawWeights(rng);
    const FrlqSynthesis s = SynthesizeFrlq(model, w);
    ASSERT_TRUE(s.ok()) << s.message;
    const std::vector<Parameter> parameters = ParametersOf(w);
    std::vector<FrlqWeights> directions;
    for (const Parameter& p : parameters) {
      FrlqWeights d = ZeroWeightDirection(w);
      p.ref(d) = 1.0;
      directions.push_back(d);
    }
    const std::vector<FrlqSynthesisDerivative> derivatives =
        DifferentiateFrlqSynthesis(model, s, directions);
    ASSERT_EQ(derivatives.size(), parameters.size());
    for (std::size_t j = 0; j < parameters.size(); ++j) {
      const FrlqSynthesisDerivative& d = derivatives[j];
      // Residual of the differentiated CARE relative to ||M||: rounding of the residual's own
      // terms, which for q up to 1e5 are ~1e5 times ||M|| (measured up to 1.3e-11).
      EXPECT_LT(d.riccati_relative_residual, 1e-10);
      FrlqWeights copy = w;
      const double value = parameters[j].ref(copy);
      double best_k = 1.0, best_c = 1.0, best_w = 1.0;
      const StateSpaceTangent dw = InputWeightRealizationTangent(w.input, directions[j].input);
      for (const double rel : {1e-3, 1e-4, 1e-5}) {
        const double h = rel * value;
        FrlqWeights plus = w, minus = w;
        parameters[j].ref(plus) += h;
        parameters[j].ref(minus) -= h;
        const FrlqSynthesis sp = SynthesizeFrlq(model, plus), sm = SynthesizeFrlq(model, minus);
        ASSERT_TRUE(sp.ok() && sm.ok());
        const MatrixXd fd_k = (sp.K - sm.K) / (2.0 * h);
        const auto stack = [](const StateSpace& c) {
          MatrixXd M(c.A.rows() + c.C.rows(), c.A.cols() + c.B.cols());
          M << c.A, c.B, c.C, c.D;
          return M;
        };
        const MatrixXd fd_c = (stack(sp.controller) - stack(sm.controller)) / (2.0 * h);
        MatrixXd dc(fd_c.rows(), fd_c.cols());
        dc << d.controller.dA, d.controller.dB, d.controller.dC, d.controller.dD;
        const StateSpace wp = plus.input.Realization(), wm = minus.input.Realization();
        const MatrixXd fd_w = (stack(wp) - stack(wm)) / (2.0 * h);
        MatrixXd dws(fd_w.rows(), fd_w.cols());
        dws << dw.dA, dw.dB, dw.dC, dw.dD;
        const double ek = RelativeError(d.dK, fd_k), ec = RelativeError(dc, fd_c),
                     ew = RelativeError(dws, fd_w);
        EXPECT_LT(ek, kEveryStepTolerance) << parameters[j].name << " draw " << draw;
        EXPECT_LT(ec, kEveryStepTolerance) << parameters[j].name << " draw " << draw;
        best_k = std::min(best_k, ek);
        best_c = std::min(best_c, ec);
        best_w = std::min(best_w, fd_w.norm() == 0.0 && dws.norm() == 0.0 ? 0.0 : ew);
      }
      EXPECT_LT(best_k, kBestStepTolerance) << parameters[j].name << " draw " << draw;
      EXPECT_LT(best_c, kBestStepTolerance) << parameters[j].name << " draw " << draw;
      EXPECT_LT(best_w, kBestStepTolerance) << parameters[j].name << " draw " << draw;
      ++checked;
    }
  }
  EXPECT_GE(checked, 80);  // 20 draws × at least 4 parameters
}

TEST(FrlqSensitivityTest, RefusesMismatchedDirections) {
  const FrlqWeights w = MakePaperWeights();
  FrlqWeights d = ZeroWeightDirection(w);
  d.input.sections = {MakePeakSection(30.0, 2.0, 0.05)};
  EXPECT_THROW(InputWeightRealizationTangent(w.input, d.input), ContractError);
  d = ZeroWeightDirection(w);
  d.output.integral_weight = 1.0;  // w has no integral action
  EXPECT_THROW(AugmentPlantTangent(MakePaperDesignModel(), w, d), ContractError);
}

}  // namespace
}  // namespace frlq
