// Tests of the nonlinear sampled-data simulation (control/nonlinear_simulation.h).
#include "control/nonlinear_simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/controller.h"
#include "control/frlq_synthesis.h"
#include "linear/simulation.h"
#include "testing/iibm.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// With every effect off the sub-stepped exponential integrator composes m exact ZOH steps of
// T/m, i.e. e^{AT} up to rounding; against the single-step closed loop the difference is
// rounding accumulated over 1500 steps of a 16-state loop (observed ~1e-12 m): 1e-9 m.
constexpr double kLinearPathTolerance_m = 1e-9;

class NonlinearSimulationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { problem_ = new Problem(testing::LoadIibmProblem()); }
  static void TearDownTestSuite() {
    delete problem_;
    problem_ = nullptr;
  }
  static StateSpace PaperController(double rate_hz) {
    const FrlqSynthesis s = SynthesizeFrlq(problem_->DefaultDesignModel(), MakePaperWeights());
    EXPECT_TRUE(s.ok()) << s.message;
    return DiscretizeController(s.controller, rate_hz, ControllerDiscretization::kZeroOrderHold);
  }
  static Problem* problem_;
};
Problem* NonlinearSimulationTest::problem_ = nullptr;

TEST_F(NonlinearSimulationTest, EffectsOffMatchesLinearSampledLoop) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  const StateSpace controller = PaperController(1000.0);
  NonlinearSimulationOptions options;  // no saturation, quantization or friction
  const double travel = problem_->spec.travel_m;
  const NonlinearSimulationResult nonlinear =
      SimulateNonlinearLoop(truth, controller, {}, travel, options);
  const ClosedLoop loop = CloseLoop(truth, controller);
  const SimulationResult linear = SimulateStep(loop.system, travel, options.horizon_s, 1e-3);
  ASSERT_EQ(nonlinear.time_s.size(), linear.time_s.size());
  for (Eigen::Index k = 0; k < linear.time_s.size(); ++k) {
    ASSERT_NEAR(nonlinear.position_m[k], linear.outputs(ClosedLoopPorts::kPosition, k),
                kLinearPathTolerance_m)
        << "k = " << k;
    ASSERT_NEAR(nonlinear.command[k], linear.outputs(ClosedLoopPorts::kCommand, k),
                1e-7 * (1.0 + std::abs(linear.outputs(ClosedLoopPorts::kCommand, k))));
  }
  EXPECT_EQ(nonlinear.saturated_samples, 0);
}

TEST_F(NonlinearSimulationTest, SaturationLimitsTheCommand) {
  const StateSpace design_plant = [] {
    Eigen::MatrixXd A(2, 2), B(2, 1);
    A << 0, 1, 0, -25;
    B << 0, 9;
    StateSpace p = MakeStateSpace(A, B, Eigen::MatrixXd::Identity(2, 2));
    p.input_names = {"command"};
    p.output_names = {"carriage_position_m", "carriage_velocity_m_s"};
    return p;
  }();
  const StateSpace pd = DiscretizeController(MakePdController({60.0, 1.0}), 1000.0,
                                             ControllerDiscretization::kZeroOrderHold);
  NonlinearSimulationOptions options;
  options.command_limit = 5.0;
  const NonlinearSimulationResult limited =
      SimulateNonlinearLoop(design_plant, pd, {}, 0.5588, options);
  options.command_limit = std::numeric_limits<double>::infinity();
  const NonlinearSimulationResult free =
      SimulateNonlinearLoop(design_plant, pd, {}, 0.5588, options);
  EXPECT_LE(limited.command.cwiseAbs().maxCoeff(), 5.0);
  EXPECT_GT(free.command.cwiseAbs().maxCoeff(), 5.0 * 1.5);  // 60·0.5588 = 33.5 at t = 0
  EXPECT_GT(limited.saturated_samples, 0);
  // The limited loop is slower: at 0.2 s it is behind.
  EXPECT_LT(limited.position_m[200], free.position_m[200]);
}

TEST_F(NonlinearSimulationTest, QuantizedMeasurementIsWholeCounts) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  NonlinearSimulationOptions options;
  options.counts_per_metre = problem_->spec.counts_per_metre;
  options.velocity = VelocityMeasurement::kEncoderDifference;
  const NonlinearSimulationResult r =
      SimulateNonlinearLoop(truth, PaperController(1000.0), {}, problem_->spec.travel_m, options);
  for (Eigen::Index k = 0; k < r.time_s.size(); ++k) {
    const double counts = r.measured_position_m[k] * options.counts_per_metre;
    ASSERT_NEAR(counts, std::round(counts), 1e-6);
    ASSERT_LE(std::abs(r.measured_position_m[k] - r.position_m[k]),
              0.5 / options.counts_per_metre + 1e-12);
  }
}

TEST_F(NonlinearSimulationTest, BearingFrictionOpposesMotionAndIsBounded) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  NonlinearSimulationOptions options;
  options.friction =
      MakeBearingFriction(problem_->truth, Eigen::VectorXd(), "carriage", "beam3", 20.0);
  // dv_rel/dt per newton of (opposing) friction = -(1/M + 1/M3): friction decelerates the
  // relative motion of carriage (M = 14.97 kg) and beam M3 (62.79 kg).
  EXPECT_NEAR(options.friction.relative_velocity.dot(options.friction.force_input),
              -(1.0 / 14.97 + 1.0 / 62.79), 1e-12);
  std::string error;
  ASSERT_TRUE(options.IsValid(truth.num_states(), 1e-3, &error)) << error;
  const NonlinearSimulationResult with =
      SimulateNonlinearLoop(truth, PaperController(1000.0), {}, problem_->spec.travel_m, options);
  EXPECT_LE(with.friction_force_n.cwiseAbs().maxCoeff(), 20.0);
  EXPECT_GT(with.friction_force_n.cwiseAbs().maxCoeff(), 19.0);  // sliding during the move
  options.friction.force_n = 0.0;
  const NonlinearSimulationResult without =
      SimulateNonlinearLoop(truth, PaperController(1000.0), {}, problem_->spec.travel_m, options);
  // Friction slows the move.
  EXPECT_LT(with.position_m[150], without.position_m[150]);
}

TEST_F(NonlinearSimulationTest, TooFewSubstepsForStiffFrictionIsRejected) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  NonlinearSimulationOptions options;
  options.friction =
      MakeBearingFriction(problem_->truth, Eigen::VectorXd(), "carriage", "beam3", 100.0, 1e-5);
  options.substeps = 1;
  std::string error;
  EXPECT_FALSE(options.IsValid(truth.num_states(), 1e-3, &error));
  EXPECT_NE(error.find("sub-steps"), std::string::npos) << error;
}

}  // namespace
}  // namespace frlq
