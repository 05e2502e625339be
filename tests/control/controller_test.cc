// Tests of the FRLQ/PD tracking controllers and their discretization.
#include "control/controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "control/frlq_synthesis.h"
#include "core/input_error.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// Exact algebra on 3..6-state matrices with entries up to ~1e3: 1e-9 relative.
constexpr double kAlgebraTolerance = 1e-9;
// ZOH of the controller at T = 0.5 ms: the sampled response differs from the continuous one by
// O(ωT/2) relative in the dynamic part (a half-sample lag); at 100 rad/s ωT/2 = 0.025. We check
// up to 100 rad/s (1/63 of the 1000 Hz Nyquist frequency) with 3 %.
constexpr double kZohRelativeTolerance = 0.03;
// Tustin's error is O((ωT)²/12) relative: 2e-4 at 100 rad/s; 1e-3 leaves a margin.
constexpr double kTustinRelativeTolerance = 1e-3;
constexpr double kServoRateHz = 2000.0;

std::complex<double> Response(const StateSpace& system, double omega_rad_s, Eigen::Index input) {
  const Eigen::Index n = system.num_states();
  const std::complex<double> s =
      system.is_discrete() ? std::exp(std::complex<double>(0.0, omega_rad_s * system.sample_time_s))
                           : std::complex<double>(0.0, omega_rad_s);
  std::complex<double> value = system.D(0, input);
  if (n == 0) return value;
  const Eigen::MatrixXcd M =
      s * Eigen::MatrixXcd::Identity(n, n) - system.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x =
      M.partialPivLu().solve(system.B.col(input).cast<std::complex<double>>());
  return value + (system.C.row(0).cast<std::complex<double>>() * x)(0);
}

// Continuous DC gain D - C A^{-1} B of the controller (all inputs).
Eigen::MatrixXd DcGain(const StateSpace& c) {
  if (c.num_states() == 0) return c.D;
  return c.D - c.C * c.A.fullPivLu().solve(c.B);
}

// Closed loop of the design model with a continuous controller, input r, output y.
StateSpace CloseLoop(const StateSpace& plant, const StateSpace& controller) {
  const Eigen::Index n = plant.num_states(), nc = controller.num_states();
  const Eigen::MatrixXd Dr = controller.D.col(0), Dx = controller.D.rightCols(n);
  const Eigen::MatrixXd Br = controller.B.col(0), Bx = controller.B.rightCols(n);
  Eigen::MatrixXd A(n + nc, n + nc), B(n + nc, 1), C = Eigen::MatrixXd::Zero(1, n + nc);
  A.topLeftCorner(n, n) = plant.A + plant.B * Dx;
  A.topRightCorner(n, nc) = plant.B * controller.C;
  A.bottomLeftCorner(nc, n) = Bx;
  A.bottomRightCorner(nc, nc) = controller.A;
  B.topRows(n) = plant.B * Dr;
  B.bottomRows(nc) = Br;
  C.leftCols(n) = plant.C;
  return MakeStateSpace(A, B, C);
}

Eigen::VectorXcd Sorted(Eigen::VectorXcd poles) {
  std::sort(poles.data(), poles.data() + poles.size(), [](auto a, auto b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return poles;
}

FrlqSynthesis PaperSynthesis() {
  return SynthesizeFrlq(MakePaperDesignModel(PaperDesignModel::kRounded), MakePaperWeights());
}

TEST(FrlqController, NamesAndShapes) {
  const StateSpace c = PaperSynthesis().controller;
  std::string error;
  ASSERT_TRUE(c.IsValid(&error)) << error;
  EXPECT_EQ(c.num_states(), 1);
  EXPECT_EQ(c.input_names, (std::vector<std::string>{"reference_m", "position_m", "velocity_m_s"}));
  EXPECT_EQ(c.output_names, (std::vector<std::string>{"command"}));
  EXPECT_EQ(c.state_names, (std::vector<std::string>{"weight_state_0"}));
  EXPECT_FALSE(c.is_discrete());
}

TEST(FrlqController, FeedthroughIsKxAndSteadyStateGainFollowsFromWeightState) {
  const FrlqSynthesis s = PaperSynthesis();
  const StateSpace& c = s.controller;
  const double Kx = s.Kx(0), Kv = s.Kx(1), Kz = s.Kz(0);
  // Instantaneous response to a position error is Kx (the D matrix).
  EXPECT_NEAR(c.D(0, 0), Kx, kAlgebraTolerance * Kx);
  EXPECT_NEAR(c.D(0, 1), -Kx, kAlgebraTolerance * Kx);
  EXPECT_NEAR(c.D(0, 2), -Kv, kAlgebraTolerance * Kx);
  // Static position error: the weight state settles at z = Aw^{-1}(-Bw) u, so
  // u = Kx err / (1 + Kz (-Aw)^{-1} Bw) (decision: the weight state is inside the controller;
  // for the first-order weight (-Aw)^{-1} Bw = α).
  const double alpha = 0.02;
  const double expected = Kx / (1.0 + Kz * alpha);
  const Eigen::MatrixXd dc = DcGain(c);
  EXPECT_NEAR(dc(0, 0), expected, kAlgebraTolerance * std::abs(expected));
  EXPECT_NEAR(dc(0, 1), -expected, kAlgebraTolerance * std::abs(expected));
  // In the paper's coordinates the same static gain is Kx_e/(r (1 + β Kz_e)).
  const PaperGains g = PaperTable2Gains(s);
  EXPECT_NEAR(dc(0, 0), g.Kx / (1.0 * (1.0 + 0.2 * g.Kz)), kAlgebraTolerance * expected);
}

TEST(FrlqController, ConstantWeightSteadyStateGainEqualsKx) {
  FrlqWeights weights = MakePaperWeights();
  weights.input.sections.clear();
  const FrlqSynthesis s = SynthesizeFrlq(MakePaperDesignModel(), weights);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(DcGain(s.controller)(0, 0), s.Kx(0), kAlgebraTolerance * s.Kx(0));
}

TEST(FrlqController, ClosedLoopReproducesSynthesisPolesAndTracks) {
  FrlqWeights with_peak = MakePaperWeights();
  with_peak.input.sections.push_back(MakePeakSection(36.0, 5.0, 0.1));
  FrlqWeights with_integral = with_peak;
  with_integral.output.integral_weight = 200.0;
  for (const FrlqWeights& weights : {MakePaperWeights(), with_peak, with_integral}) {
    const StateSpace plant = MakePaperDesignModel(PaperDesignModel::kMeasured);
    const FrlqSynthesis s = SynthesizeFrlq(plant, weights);
    ASSERT_TRUE(s.ok()) << s.message;
    const StateSpace loop = CloseLoop(plant, s.controller);
    const Eigen::VectorXcd loop_poles = Sorted(loop.A.eigenvalues());
    const Eigen::VectorXcd design_poles = Sorted(s.closed_loop_poles);
    ASSERT_EQ(loop_poles.size(), design_poles.size());
    for (Eigen::Index i = 0; i < loop_poles.size(); ++i) {
      EXPECT_NEAR(std::abs(loop_poles(i) - design_poles(i)), 0.0, 1e-7 * std::abs(design_poles(i)));
    }
    // Unit DC gain from reference to position: zero steady-state error for a step.
    EXPECT_NEAR(DcGain(loop)(0, 0), 1.0, 1e-9);
  }
}

TEST(FrlqController, IntegralActionTracksWithoutPlantIntegrator) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -4, -1;
  B << 0, 1;
  C << 1, 0;
  const StateSpace plant = MakeStateSpace(A, B, C);
  FrlqWeights weights = MakePaperWeights();
  weights.output.integral_weight = 100.0;
  const FrlqSynthesis s = SynthesizeFrlq(plant, weights);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(s.controller.state_names.back(), "integral_of_position_error_m_s");
  EXPECT_NEAR(DcGain(CloseLoop(plant, s.controller))(0, 0), 1.0, 1e-9);
  EXPECT_THROW(MakeFrlqController(s.augmented, Eigen::MatrixXd::Zero(1, 2)), ContractError);
}

TEST(PdController, GainsNamesAndClosedLoop) {
  const StateSpace pd = MakePdController(PdGains{40.0, 0.8});
  EXPECT_EQ(pd.num_states(), 0);
  EXPECT_DOUBLE_EQ(pd.D(0, 0), 40.0);
  EXPECT_DOUBLE_EQ(pd.D(0, 1), -40.0);
  EXPECT_DOUBLE_EQ(pd.D(0, 2), -0.8);
  EXPECT_EQ(pd.input_names[2], "velocity_m_s");
  const StateSpace plant = MakePaperDesignModel();
  const StateSpace loop = CloseLoop(plant, pd);
  // Characteristic polynomial s² + (25 + 9 Kd) s + 9 Kp.
  const Eigen::VectorXcd poles = loop.A.eigenvalues();
  const std::complex<double> sum = poles(0) + poles(1), product = poles(0) * poles(1);
  EXPECT_NEAR(sum.real(), -(25.0 + 9.0 * 0.8), 1e-10);
  EXPECT_NEAR(product.real(), 9.0 * 40.0, 1e-9);
  EXPECT_NEAR(DcGain(loop)(0, 0), 1.0, 1e-12);
  std::string error;
  EXPECT_FALSE((PdGains{-1.0, 0.0}).IsValid(&error));
  EXPECT_NE(error.find("kp_per_m = -1"), std::string::npos) << error;
  EXPECT_THROW(MakePdController(PdGains{1.0, -2.0}), ContractError);
}

TEST(DiscretizeController, MatchesContinuousWellBelowNyquistAt2kHz) {
  FrlqWeights weights = MakePaperWeights();
  weights.input.sections.push_back(MakePeakSection(36.0, 5.0, 0.1));
  const FrlqSynthesis s = SynthesizeFrlq(MakePaperDesignModel(), weights);
  ASSERT_TRUE(s.ok());
  for (const auto method :
       {ControllerDiscretization::kZeroOrderHold, ControllerDiscretization::kTustin}) {
    const StateSpace sampled = DiscretizeController(s.controller, kServoRateHz, method);
    EXPECT_DOUBLE_EQ(sampled.sample_time_s, 1.0 / kServoRateHz);
    EXPECT_EQ(sampled.input_names, s.controller.input_names);
    const double tolerance = method == ControllerDiscretization::kZeroOrderHold
                                 ? kZohRelativeTolerance
                                 : kTustinRelativeTolerance;
    for (Eigen::Index input = 0; input < 3; ++input) {
      for (double w = 0.1; w <= 100.0; w *= 1.25) {
        const std::complex<double> continuous = Response(s.controller, w, input);
        const std::complex<double> discrete = Response(sampled, w, input);
        EXPECT_LE(std::abs(discrete - continuous), tolerance * std::abs(continuous))
            << "input " << input << " at " << w << " rad/s";
      }
      // Both methods preserve the DC gain exactly (up to rounding).
      EXPECT_NEAR(std::abs(Response(sampled, 0.0, input) - Response(s.controller, 0.0, input)), 0.0,
                  1e-8 * std::max(1.0, std::abs(Response(s.controller, 0.0, input))));
    }
  }
}

TEST(DiscretizeController, StaticPdIsRateIndependentAndBadRatesThrow) {
  const StateSpace pd = MakePdController(PdGains{30.0, 1.0});
  const StateSpace sampled = DiscretizeController(pd, 5000.0, ControllerDiscretization::kTustin);
  EXPECT_DOUBLE_EQ(sampled.sample_time_s, 2e-4);
  EXPECT_EQ(sampled.D, pd.D);
  EXPECT_THROW(DiscretizeController(pd, 0.0, ControllerDiscretization::kZeroOrderHold),
               ContractError);
  EXPECT_THROW(DiscretizeController(sampled, 1000.0, ControllerDiscretization::kZeroOrderHold),
               ContractError);
}

}  // namespace
}  // namespace frlq
