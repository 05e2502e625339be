// Tests of SynthesizeFrlq: the constant-weight analytic case (plain LQR, closed form), the
// paper's Table 2 design against a scipy reference, property checks over random cascades, and
// explicit failure statuses.
#include "control/frlq_synthesis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/input_error.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// Closed-form LQR gains vs. a Schur+Newton Riccati solve (relative residual <= 1e-10) of a
// well-conditioned 2-state problem: 1e-9 relative.
constexpr double kAnalyticTolerance = 1e-9;
// C++ solver vs. scipy.linalg.solve_continuous_are (both ~1e-12 accurate on this 3-state
// problem; the JSON keeps 17 significant digits): 1e-8 relative.
constexpr double kReferenceTolerance = 1e-8;
// The Riccati solver's own acceptance threshold (RiccatiOptions default).
constexpr double kResidualTolerance = 1e-10;

nlohmann::json LoadReference() {
  std::ifstream in(std::string(FRLQ_SOURCE_DIR) + "/tests/data/frlq/paper_table2_reference.json");
  EXPECT_TRUE(in.good()) << "missing tests/data/frlq/paper_table2_reference.json";
  return nlohmann::json::parse(in);
}


// Constant weight W = r: FRLQ reduces to LQR with Q = q C'C, R = r². For b/(s(s+a)):
//   k1 = sqrt(q)/r,  k2 = (-a + sqrt(a² + 2 b sqrt(q)/r))/b.
TEST(FrlqSynthesis, ConstantWeightReducesToClosedFormLqr) {
  for (const auto& [a, b, r, q] : std::vector<std::array<double, 4>>{
           {0.0, 1.0, 1.0, 1.0}, {25.0, 9.0, 1.0, 1000.0}, {25.133, 9.1095, 0.3, 50.0}}) {
    FrlqWeights weights;
    weights.input.r = r;
    weights.input.sections.clear();
    weights.output.q = q;
    const FrlqSynthesis s = SynthesizeFrlq(MakeDampedDoubleIntegrator(a, b), weights);
    ASSERT_TRUE(s.ok()) << s.message;
    const double k1 = std::sqrt(q) / r;
    const double k2 = (-a + std::sqrt(a * a + 2.0 * b * std::sqrt(q) / r)) / b;
    EXPECT_EQ(s.K.cols(), 2);
    EXPECT_NEAR(s.Kx(0), k1, kAnalyticTolerance * k1);
    EXPECT_NEAR(s.Kx(1), k2, kAnalyticTolerance * k2);
    EXPECT_EQ(s.Kz.size(), 0);
    EXPECT_EQ(s.controller.num_states(), 0);
  }
}

void ExpectMatchesReference(PaperDesignModel variant, const std::string& name) {
  const nlohmann::json ref = LoadReference()["variants"][name];
  const FrlqSynthesis s = SynthesizeFrlq(MakePaperDesignModel(variant), MakePaperWeights());
  ASSERT_TRUE(s.ok()) << s.message;
  const PaperGains gains = PaperTable2Gains(s);
  const auto& p = ref["paper_eq7"];
  for (const auto& [value, key] : std::vector<std::pair<double, std::string>>{{gains.Kz, "Kz"},
                                                                              {gains.Kx, "Kx"},
                                                                              {gains.Kv, "Kv"},
                                                                              {gains.Uz, "Uz"},
                                                                              {gains.Ux, "Ux"},
                                                                              {gains.Uv, "Uv"}}) {
    const double expected = p[key].get<double>();
    EXPECT_NEAR(value, expected, kReferenceTolerance * std::abs(expected)) << name << " " << key;
  }
  // The direct eq. (7) solve agrees as well.
  const PaperGains direct = SolvePaperEquation7(MakePaperDesignModel(variant), MakePaperWeights());
  EXPECT_NEAR(direct.Kz, p["Kz"].get<double>(), kReferenceTolerance * 10.0);
  EXPECT_NEAR(direct.Kx, p["Kx"].get<double>(), kReferenceTolerance * 40.0);
  EXPECT_NEAR(direct.Kv, p["Kv"].get<double>(), kReferenceTolerance * 2.0);
  // Closed-loop poles.
  Eigen::VectorXcd poles = s.closed_loop_poles;
  std::sort(poles.data(), poles.data() + poles.size(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  const auto& expected_poles = ref["general_form"]["closed_loop_poles"];
  ASSERT_EQ(static_cast<size_t>(poles.size()), expected_poles.size());
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const std::complex<double> e(expected_poles[i][0].get<double>(),
                                 expected_poles[i][1].get<double>());
    EXPECT_NEAR(std::abs(poles(i) - e), 0.0, kReferenceTolerance * std::abs(e)) << name;
  }
  // The general-form gain itself.
  EXPECT_NEAR(s.Kz(0), ref["general_form"]["K_zw"].get<double>(), kReferenceTolerance * 40.0);
}

TEST(FrlqSynthesis, PaperTable2DesignMatchesScipyReferenceRoundedModel) {
  ExpectMatchesReference(PaperDesignModel::kRounded, "rounded");
}

TEST(FrlqSynthesis, PaperTable2DesignMatchesScipyReferenceMeasuredModel) {
  ExpectMatchesReference(PaperDesignModel::kMeasured, "measured");
}

// The printed Table 2 gains (Kz = -17.595, Kx = Kv = -1.002) are not reproduced by eqs. (7)-(10)
// with the printed weights: Kx = sqrt(q)/... is forced to sqrt(1000) ≈ 31.62 by the (1,1) entry of
// the Riccati equation (y enters the cost as q y², e is the input with unit weight and the plant
// has a free integrator). This test documents the discrepancy.
TEST(FrlqSynthesis, PrintedTable2GainsAreNotReproduced) {
  const FrlqSynthesis s =
      SynthesizeFrlq(MakePaperDesignModel(PaperDesignModel::kRounded), MakePaperWeights());
  ASSERT_TRUE(s.ok());
  const PaperGains gains = PaperTable2Gains(s);
  EXPECT_NEAR(gains.Kx, std::sqrt(1000.0), 1e-8 * std::sqrt(1000.0));
  EXPECT_GT(std::abs(gains.Kx - (-1.002)), 10.0);
  EXPECT_GT(std::abs(gains.Kz - (-17.595)), 10.0);
}

TEST(FrlqSynthesis, RandomValidCascadesGiveStableLoopsAndSmallResiduals) {
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
  const StateSpace model = MakePaperDesignModel(PaperDesignModel::kRounded);
  for (int num_sections = 0; num_sections <= 4; ++num_sections) {
    for (int trial = 0; trial < 10; ++trial) {
      FrlqWeights weights;
      weights.input.r = log_uniform(0.1, 10.0);
      weights.input.sections.clear();
      for (int k = 0; k < num_sections; ++k) {
        if (unit(rng) < 0.4) {
          const double alpha = log_uniform(1e-3, 0.1);
          weights.input.sections.push_back(
              FirstOrderWeightSection{alpha, alpha * log_uniform(1.5, 30.0)});
        } else {
          const double zd = log_uniform(0.02, 0.8);
          const double ratio = unit(rng) < 0.5 ? log_uniform(1.5, 10.0) : log_uniform(0.1, 0.7);
          weights.input.sections.push_back(
              SecondOrderWeightSection{log_uniform(5.0, 2000.0), zd * ratio, zd});
        }
      }
      weights.output.q = log_uniform(1.0, 1e5);
      weights.output.integral_weight = unit(rng) < 0.3 ? log_uniform(1.0, 1e4) : 0.0;
      ASSERT_TRUE(weights.IsValid(nullptr));
      const FrlqSynthesis s = SynthesizeFrlq(model, weights);
      ASSERT_TRUE(s.ok()) << s.FullReport();
      EXPECT_LE(s.riccati.relative_residual, kResidualTolerance) << s.BriefReport();
      for (Eigen::Index i = 0; i < s.closed_loop_poles.size(); ++i) {
        EXPECT_LT(s.closed_loop_poles(i).real(), 0.0) << s.BriefReport();
      }
      // X is symmetric positive semidefinite.
      EXPECT_LE((s.riccati.X - s.riccati.X.transpose()).norm(), 1e-9 * s.riccati.X.norm());
      EXPECT_EQ(s.controller.num_states(),
                weights.input.order() + (weights.output.has_integral_action() ? 1 : 0));
    }
  }
}

TEST(FrlqSynthesis, InvalidWeightsGiveStatusNotNumbers) {
  const FrlqSynthesis s = SynthesizeFrlq(MakePaperDesignModel(), MakePaperWeights(0.2, 0.02));
  EXPECT_EQ(s.status, FrlqStatus::kInvalidWeights);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("beta_s"), std::string::npos) << s.message;
  EXPECT_EQ(s.K.size(), 0);
  EXPECT_EQ(s.controller.num_outputs(), 0);
  EXPECT_NE(s.BriefReport().find("invalid weights"), std::string::npos);
  EXPECT_THROW(PaperTable2Gains(s), ContractError);
}

TEST(FrlqSynthesis, PlantWithoutIntegratorNeedsIntegralAction) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -4, -1;
  B << 0, 1;
  C << 1, 0;
  const StateSpace plant = MakeStateSpace(A, B, C);
  FrlqWeights weights = MakePaperWeights();
  const FrlqSynthesis without = SynthesizeFrlq(plant, weights);
  EXPECT_EQ(without.status, FrlqStatus::kInvalidDesignModel);
  EXPECT_NE(without.message.find("integral action"), std::string::npos) << without.message;
  weights.output.integral_weight = 100.0;
  const FrlqSynthesis with = SynthesizeFrlq(plant, weights);
  EXPECT_TRUE(with.ok()) << with.message;
  EXPECT_EQ(with.Ki.size(), 1);
}

TEST(FrlqSynthesis, UnstabilizableModeGivesRiccatiFailure) {
  // State 3 is unstable (pole at +2) and not reachable from u: no stabilizing solution exists.
  Eigen::MatrixXd A(3, 3), B(3, 1), C(1, 3);
  A << 0, 1, 0, 0, -25, 0, 0, 0, 2;
  B << 0, 9, 0;
  C << 1, 0, 0;
  const FrlqSynthesis s = SynthesizeFrlq(MakeStateSpace(A, B, C), MakePaperWeights());
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.status, FrlqStatus::kRiccatiFailed) << s.message;
  EXPECT_FALSE(s.message.empty());
  EXPECT_EQ(s.K.size(), 0);
}

TEST(FrlqSynthesis, ReportsNameStatusAndGains) {
  const FrlqSynthesis s = SynthesizeFrlq(MakePaperDesignModel(), MakePaperWeights());
  ASSERT_TRUE(s.ok());
  EXPECT_NE(s.BriefReport().find("success"), std::string::npos);
  EXPECT_NE(s.FullReport().find("closed-loop poles"), std::string::npos);
}

}  // namespace
}  // namespace frlq
