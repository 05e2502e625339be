// Tests of the design directions (src/tune/design_directions.h): central differences of
// DesignSpace::ToWeights / ToPdGains in every free coordinate, on 20 seeded random points of a
// space with every kind of FRLQ variable (first-order α, β/α, r, q, a peak section, a second
// first-order section) and on a PD space.
#include "tune/design_directions.h"

#include <gtest/gtest.h>

#include <random>
#include <variant>

#include "core/input_error.h"
#include "tune/tuning_config.h"

namespace frlq {
namespace {

// The map is a composition of exp/products: central differences at h = 1e-6 agree to O(h^2)
// plus rounding eps/h ~ 1e-10 relative.
constexpr double kTolerance = 1e-8;

std::vector<double> Numbers(const FrlqWeights& w) {
  std::vector<double> out = {w.input.r, w.output.q, w.output.integral_weight};
  for (const WeightSection& s : w.input.sections) {
    if (const auto* f = std::get_if<FirstOrderWeightSection>(&s)) {
      out.push_back(f->alpha_s);
      out.push_back(f->beta_s);
    } else {
      const auto& p = std::get<SecondOrderWeightSection>(s);
      out.push_back(p.frequency_rad_s);
      out.push_back(p.numerator_damping);
      out.push_back(p.denominator_damping);
    }
  }
  return out;
}

DesignSpace Space(const std::string& yaml) {
  const std::string text = "output_directory: /tmp/frlq_dd\nproblem: problems/iibm_axis1\n" +
                           yaml +
                           "objective: feedback_disturbance\noptimizer: {backend: ipopt}\n";
  return LoadTuningConfigString(text, "t.yaml").design;
}

TEST(DesignDirectionsTest, FrlqDirectionsAgreeWithDifferencesOfToWeights) {
  const DesignSpace space = Space(R"(design:
  controller: frlq
  variables:
    alpha_s: {initial: 0.02, lower: 0.001, upper: 0.5, scale: log}
    beta_over_alpha: {initial: 10.0, lower: 1.5, upper: 300.0, scale: log}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
    r: {initial: 1.0, lower: 0.5, upper: 2.0, scale: linear}
  sections:
    - {type: peak, frequency_rad_s: {initial: 36.0, lower: 20.0, upper: 60.0, scale: log},
       gain: {initial: 5.0, lower: 1.5, upper: 20.0, scale: log},
       denominator_damping: {initial: 0.1, lower: 0.02, upper: 0.5, scale: log}}
    - {type: first_order, alpha_s: {initial: 0.01, lower: 0.001, upper: 0.1, scale: log},
       beta_over_alpha: {initial: 3.0, lower: 1.5, upper: 10.0, scale: linear}}
)");
  ASSERT_EQ(space.num_free(), 9);
  EXPECT_EQ(DesignDirectionsUnsupported(space), "");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int draw = 0; draw < 20; ++draw) {
    Eigen::VectorXd x(space.num_free());
    for (Eigen::Index j = 0; j < x.size(); ++j) x[j] = u(rng);
    const std::vector<FrlqWeights> d = FrlqWeightDirections(space, x);
    ASSERT_EQ(d.size(), 9u);
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      const double h = 1e-6;
      Eigen::VectorXd p = x, m = x;
      p[j] += h;
      m[j] -= h;
      const std::vector<double> wp = Numbers(space.ToWeights(p)), wm = Numbers(space.ToWeights(m));
      const std::vector<double> exact = Numbers(d[j]);
      ASSERT_EQ(exact.size(), wp.size());
      for (std::size_t i = 0; i < exact.size(); ++i) {
        const double fd = (wp[i] - wm[i]) / (2 * h);
        EXPECT_NEAR(exact[i], fd, kTolerance * std::max(1.0, std::abs(fd)))
            << "draw " << draw << " variable " << space.free_names()[j] << " number " << i;
      }
    }
  }
}

TEST(DesignDirectionsTest, PdDirectionsAndTheUnsupportedCase) {
  const DesignSpace pd = Space(R"(design:
  controller: pd
  variables:
    kp_per_m: {initial: 30.0, lower: 1.0, upper: 1000.0, scale: log}
    kd_per_m_s: {initial: 1.0, lower: 0.0, upper: 10.0, scale: linear}
)");
  Eigen::VectorXd x(2);
  x << 0.3, 0.6;
  const std::vector<PdGains> d = PdGainDirections(pd, x);
  const double h = 1e-6;
  for (int j = 0; j < 2; ++j) {
    Eigen::VectorXd p = x, m = x;
    p[j] += h;
    m[j] -= h;
    const PdGains gp = pd.ToPdGains(p), gm = pd.ToPdGains(m);
    EXPECT_NEAR(d[j].kp_per_m, (gp.kp_per_m - gm.kp_per_m) / (2 * h), 1e-6 * 1000.0);
    EXPECT_NEAR(d[j].kd_per_m_s, (gp.kd_per_m_s - gm.kd_per_m_s) / (2 * h), 1e-8 * 10.0);
  }
  const DesignSpace integral = Space(R"(design:
  controller: frlq
  variables:
    alpha_s: {value: 0.02}
    beta_over_alpha: {value: 10.0}
    q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log}
    integral_weight: {initial: 1.0, lower: 0.0, upper: 10.0, scale: linear}
)");
  EXPECT_NE(DesignDirectionsUnsupported(integral), "");
  EXPECT_THROW(FrlqWeightDirections(integral, Eigen::VectorXd::Constant(2, 0.5)), ContractError);
}

}  // namespace
}  // namespace frlq
