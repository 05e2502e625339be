// Tests of the plant/controller interconnection (control/closed_loop.h).
#include "control/closed_loop.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/controller.h"
#include "core/input_error.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/simulation.h"
#include "linear/step_metrics.h"

namespace frlq {
namespace {

// A 2-state plant x'' = -a x' + b u with the output names the loop expects.
StateSpace MakeSecondOrderPlant(double a, double b) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(2, 2);
  A << 0, 1, 0, -a;
  B << 0, b;
  C.setIdentity();
  StateSpace plant = MakeStateSpace(A, B, C);
  plant.state_names = {"carriage_position_m", "carriage_velocity_m_s"};
  plant.input_names = {"command"};
  plant.output_names = {"carriage_position_m", "carriage_velocity_m_s"};
  return plant;
}

// Exact ZOH simulation of a continuous system driven by a step is exact at the samples; the
// only error is rounding in expm and the recursion (~1e-13 per step, 1e3 steps).
constexpr double kExactSimulationTolerance = 1e-9;

TEST(ClosedLoopTest, PdOnDoubleIntegratorMatchesAnalyticSecondOrderStep) {
  // x'' = b u, u = Kp (r - x) - Kd v  =>  x/r = b Kp / (s² + b Kd s + b Kp).
  const double b = 2.0, wn = 10.0, zeta = 0.5;
  const PdGains gains{wn * wn / b, 2.0 * zeta * wn / b};
  const ClosedLoop loop = CloseLoop(MakeSecondOrderPlant(0.0, b), MakePdController(gains));
  ASSERT_EQ(loop.stability, LoopStability::kStable) << loop.message;
  EXPECT_EQ(loop.num_plant_states, 2);
  EXPECT_EQ(loop.num_controller_states, 0);

  const double travel = 0.5588, T = 1e-3;
  const SimulationResult sim =
      SimulateStep(loop.system, travel, 1.0, T, ClosedLoopPorts::kReference);
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  for (Eigen::Index k = 0; k < sim.time_s.size(); ++k) {
    const double t = sim.time_s[k];
    const double analytic =
        travel *
        (1.0 - std::exp(-zeta * wn * t) *
                   (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
    ASSERT_NEAR(sim.outputs(ClosedLoopPorts::kPosition, k), analytic, kExactSimulationTolerance)
        << "t = " << t;
    // The command output is u = Kp (r - x) - Kd v.
    const double u = gains.kp_per_m * (travel - sim.outputs(ClosedLoopPorts::kPosition, k)) -
                     gains.kd_per_m_s * sim.outputs(ClosedLoopPorts::kVelocity, k);
    ASSERT_NEAR(sim.outputs(ClosedLoopPorts::kCommand, k), u, 1e-9);
  }
  // Poles are the roots of s² + 2 ζ ωn s + ωn².
  for (Eigen::Index i = 0; i < loop.poles.size(); ++i) {
    EXPECT_NEAR(loop.poles[i].real(), -zeta * wn, 1e-10);
    EXPECT_NEAR(std::abs(loop.poles[i].imag()), wd, 1e-10);
  }
}

TEST(ClosedLoopTest, SampledDataLoopApproachesContinuousLoopAsRateGrows) {
  const StateSpace plant = MakeSecondOrderPlant(25.0, 9.0);
  const StateSpace pd = MakePdController({25.0, 1.0});
  const ClosedLoop continuous = CloseLoop(plant, pd);
  ASSERT_TRUE(continuous.is_stable());
  const double travel = 0.5588, horizon = 1.0;
  auto max_error_at = [&](double rate_hz) {
    const StateSpace sampled_pd =
        DiscretizeController(pd, rate_hz, ControllerDiscretization::kZeroOrderHold);
    const ClosedLoop sampled = CloseLoop(plant, sampled_pd);
    EXPECT_TRUE(sampled.is_stable()) << sampled.message;
    EXPECT_TRUE(sampled.system.is_discrete());
    const double T = 1.0 / rate_hz;
    const SimulationResult s = SimulateStep(sampled.system, travel, horizon, T);
    const SimulationResult c = SimulateStep(continuous.system, travel, horizon, T);
    return (s.outputs.row(0) - c.outputs.row(0)).cwiseAbs().maxCoeff();
  };
  const double error_1k = max_error_at(1000.0);
  const double error_5k = max_error_at(5000.0);
  // The sampled loop acts like a delay of about T/2: the error is O(T). At 5 kHz it must be
  // below 0.1 % of the travel and about 5 times smaller than at 1 kHz (allow 3).
  EXPECT_LT(error_5k, 1e-3 * travel);
  EXPECT_LT(error_5k, error_1k / 3.0);
}

TEST(ClosedLoopTest, SinusoidalFeedbackDisturbanceAmplitudeEqualsClosedLoopGain) {
  const StateSpace plant = MakeSecondOrderPlant(25.0, 9.0);
  const double amplitude = 0.2794, omega = 36.0, T = 1e-3;
  for (const bool sampled : {false, true}) {
    const StateSpace pd = sampled ? DiscretizeController(MakePdController({25.0, 1.0}), 1.0 / T,
                                                         ControllerDiscretization::kZeroOrderHold)
                                  : MakePdController({25.0, 1.0});
    const ClosedLoop loop = CloseLoop(plant, pd);
    ASSERT_TRUE(loop.is_stable());
    const Eigen::Index N = 4001;  // 4 s: the slowest closed-loop mode (~1/4 s) has decayed
    Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(4, N);
    inputs.row(ClosedLoopPorts::kPositionDisturbance) =
        SinusoidSamples(amplitude, omega, 0.0, T, N).transpose();
    const SimulationResult sim = SimulateInputSequence(loop.system, inputs, T);
    const double simulated =
        SteadyStateAmplitude(sim.time_s, sim.outputs.row(ClosedLoopPorts::kPosition), 3.0);
    const std::complex<double> gain =
        FrequencyResponse(loop.system, Eigen::VectorXd::Constant(1, omega),
                          ClosedLoopPorts::kPosition, ClosedLoopPorts::kPositionDisturbance)[0];
    // For the continuous loop the input is held between samples (ZOH of the sinusoid: amplitude
    // factor sinc(ωT/2) ≈ 1 - 5e-5) and the peak is read from samples (error <= 1 - cos(ωT/2)
    // ≈ 1.6e-4): 1e-3 relative covers both.
    EXPECT_NEAR(simulated, std::abs(gain) * amplitude, 1e-3 * std::abs(gain) * amplitude)
        << (sampled ? "sampled" : "continuous");
  }
}

TEST(ClosedLoopTest, UnstableLoopHasExplicitStatus) {
  // Positive position feedback u = +1·(x - r): a pole in the right half-plane.
  StateSpace controller =
      MakeStateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 3), Eigen::MatrixXd(1, 0));
  controller.D = Eigen::RowVector3d(-1.0, 1.0, 0.0);
  const ClosedLoop loop = CloseLoop(MakeSecondOrderPlant(25.0, 9.0), controller);
  EXPECT_EQ(loop.stability, LoopStability::kUnstable);
  EXPECT_FALSE(loop.is_stable());
  EXPECT_NE(loop.message.find("unstable"), std::string::npos) << loop.message;
  EXPECT_GT(loop.spectral_abscissa, 0.0);
}

TEST(ClosedLoopTest, DoubleIntegratorWithoutFeedbackIsMarginal) {
  StateSpace controller =
      MakeStateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 3), Eigen::MatrixXd(1, 0));
  const ClosedLoop loop = CloseLoop(MakeSecondOrderPlant(0.0, 1.0), controller);
  EXPECT_EQ(loop.stability, LoopStability::kMarginallyStable) << loop.message;
}

TEST(ClosedLoopTest, ForwardDisturbanceEntersAtTheCommand) {
  // Static check of the interconnection: the forward disturbance adds to u one-for-one.
  const ClosedLoop loop = CloseLoop(MakeSecondOrderPlant(25.0, 9.0), MakePdController({25.0, 1.0}));
  EXPECT_DOUBLE_EQ(loop.system.D(ClosedLoopPorts::kCommand, ClosedLoopPorts::kForwardDisturbance),
                   1.0);
  EXPECT_DOUBLE_EQ(loop.system.D(ClosedLoopPorts::kCommand, ClosedLoopPorts::kPositionDisturbance),
                   -25.0);
  EXPECT_DOUBLE_EQ(
      loop.system.D(ClosedLoopPorts::kMeasuredPosition, ClosedLoopPorts::kPositionDisturbance),
      1.0);
}

TEST(ClosedLoopTest, MissingOutputNameIsAContractError) {
  FeedbackSignals signals;
  signals.velocity_output = "no_such_output";
  EXPECT_THROW(CloseLoop(MakeSecondOrderPlant(25.0, 9.0), MakePdController({25.0, 1.0}), signals),
               ContractError);
}

}  // namespace
}  // namespace frlq
