#include "linear/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/input_error.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/step_metrics.h"

namespace frlq {
namespace {

// ZOH simulation of a step is exact at the samples; what remains is rounding accumulated over
// N steps of a contraction (|Ad| < 1), a few eps per step at most.
constexpr double kExactSampleTol = 1e-12;

TEST(SimulationTest, FirstOrderStepIsExactAtSamples) {
  const double tau = 0.05, T = 1e-3;
  const StateSpace lag = MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau),
                                        Eigen::MatrixXd::Constant(1, 1, 1.0 / tau),
                                        Eigen::MatrixXd::Constant(1, 1, 1.0));
  const SimulationResult r = SimulateStep(lag, 2.0, 0.5, T);
  ASSERT_EQ(r.time_s.size(), 501);
  EXPECT_DOUBLE_EQ(r.time_s(500), 0.5);
  EXPECT_EQ(r.inputs.rows(), 1);
  EXPECT_EQ(r.states.size(), 0);  // not requested
  for (Eigen::Index k = 0; k < r.time_s.size(); ++k) {
    EXPECT_NEAR(r.outputs(0, k), 2.0 * (1.0 - std::exp(-r.time_s(k) / tau)), kExactSampleTol);
  }
}

TEST(SimulationTest, StepSampleCountHandlesInexactQuotient) {
  const StateSpace lag =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Constant(1, 1, 1.0),
                     Eigen::MatrixXd::Constant(1, 1, 1.0));
  // 1.5 / 0.001 = 1499.9999999999998 in floating point: still 1500 periods, 1501 samples.
  EXPECT_EQ(SimulateStep(lag, 1.0, 1.5, 0.001).time_s.size(), 1501);
  EXPECT_EQ(SimulateStep(lag, 1.0, 0.0, 0.001).time_s.size(), 1);
}

TEST(SimulationTest, DoubleIntegratorParabola) {
  const StateSpace c = MakeStateSpace((Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(),
                                      (Eigen::MatrixXd(2, 1) << 0, 1).finished(),
                                      (Eigen::MatrixXd(1, 2) << 1, 0).finished());
  SimulationOptions options;
  options.record_states = true;
  const SimulationResult r = SimulateStep(c, 3.0, 1.0, 0.01, 0, options);
  ASSERT_EQ(r.states.rows(), 2);
  for (Eigen::Index k = 0; k < r.time_s.size(); ++k) {
    const double t = r.time_s(k);
    // Accumulating sums: rounding grows ~ k eps * value.
    EXPECT_NEAR(r.outputs(0, k), 1.5 * t * t, 1e-13);
    EXPECT_NEAR(r.states(1, k), 3.0 * t, 1e-13);
  }
}

// Discrete systems are iterated directly; the output at k uses x[k] and u[k] (before the update),
// including the feedthrough D.
TEST(SimulationTest, DiscreteRecurrenceWithFeedthroughAndInitialState) {
  StateSpace d = MakeStateSpace((Eigen::MatrixXd(2, 2) << 0.5, 0.1, 0.0, 0.8).finished(),
                                (Eigen::MatrixXd(2, 1) << 1, 2).finished(),
                                (Eigen::MatrixXd(1, 2) << 1, -1).finished(),
                                Eigen::MatrixXd::Constant(1, 1, 0.25));
  d.sample_time_s = 0.01;
  Eigen::MatrixXd u(1, 5);
  u << 1, -1, 2, 0, 3;
  const Eigen::Vector2d x0(1.0, -2.0);
  SimulationOptions options;
  options.record_states = true;
  const SimulationResult r = SimulateInputSequence(d, u, 0.01, x0, options);
  Eigen::VectorXd x = x0;
  for (int k = 0; k < 5; ++k) {
    const double y = (d.C * x)(0) + 0.25 * u(0, k);
    EXPECT_DOUBLE_EQ(r.outputs(0, k), y);
    EXPECT_DOUBLE_EQ(r.states(0, k), x(0));
    x = d.A * x + d.B * u(0, k);
  }
  EXPECT_DOUBLE_EQ(r.time_s(4), 0.04);
  EXPECT_THROW(SimulateInputSequence(d, u, 0.02), ContractError);  // wrong period
  EXPECT_THROW(SimulateInputSequence(d, Eigen::MatrixXd::Zero(2, 5), 0.01), ContractError);
  EXPECT_THROW(SimulateInputSequence(d, u, 0.01, Eigen::VectorXd::Zero(3)), ContractError);
}

// Property: a passive mass-spring-damper released from rest with no input loses energy
// monotonically; without damping, exact ZOH sampling conserves it.
TEST(SimulationTest, PassiveSystemEnergyDecays) {
  const double m = 2.0, k = 800.0;
  for (double c : {0.0, 3.0}) {
    const StateSpace s = MakeStateSpace((Eigen::MatrixXd(2, 2) << 0, 1, -k / m, -c / m).finished(),
                                        (Eigen::MatrixXd(2, 1) << 0, 1 / m).finished(),
                                        Eigen::MatrixXd::Identity(2, 2));
    const SimulationResult r =
        SimulateInputSequence(s, Eigen::MatrixXd::Zero(1, 2001), 1e-3, Eigen::Vector2d(0.01, 0.0));
    auto energy = [&](Eigen::Index i) {
      return 0.5 * k * r.outputs(0, i) * r.outputs(0, i) +
             0.5 * m * r.outputs(1, i) * r.outputs(1, i);
    };
    const double e0 = energy(0);
    // Rounding per step is ~eps relative: allow 1e-12 relative growth per sample.
    for (Eigen::Index i = 1; i < r.time_s.size(); ++i) {
      EXPECT_LE(energy(i), energy(i - 1) * (1.0 + 1e-12)) << "c = " << c << ", i = " << i;
    }
    if (c == 0.0) {
      EXPECT_NEAR(energy(2000), e0, 1e-10 * e0);
    } else {
      // Decay envelope e^{-c t / m} of the energy of a lightly damped oscillator at t = 2 s.
      EXPECT_LT(energy(2000), 1.1 * e0 * std::exp(-c / m * 2.0));
    }
  }
}

// A discrete lag driven by a sinusoid: after the transient, the output amplitude equals
// |H(e^{jwT})| exactly (linking simulation to the frequency response).
TEST(SimulationTest, SinusoidalSteadyStateMatchesFrequencyResponse) {
  const double a = 0.95, T = 1e-3, w = 40.0;
  StateSpace d =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, 1.0 - a),
                     Eigen::MatrixXd::Constant(1, 1, 1.0));
  d.sample_time_s = T;
  const Eigen::Index N = 20000;
  const Eigen::VectorXd u = SinusoidSamples(1.0, w, 0.3, T, N);
  EXPECT_DOUBLE_EQ(u(10), std::sin(w * 10 * T + 0.3));
  const SimulationResult r = SimulateInputSequence(d, u.transpose(), T);
  const std::complex<double> h = FrequencyResponse(d, Eigen::VectorXd::Constant(1, w))(0);
  // Steady-state samples are |H| sin(w k T + 0.3 + arg H) exactly once a^k is negligible.
  for (Eigen::Index k = N - 200; k < N; ++k) {
    const double expected = std::abs(h) * std::sin(w * k * T + 0.3 + std::arg(h));
    EXPECT_NEAR(r.outputs(0, k), expected, 1e-12);
  }
  // Sampled peaks fall slightly below the true amplitude (samples miss the crest by up to
  // wT/2 in phase): |H| cos(wT/2) <= amplitude <= |H|.
  const double amplitude = SteadyStateAmplitude(r.time_s, r.outputs.row(0).transpose(), 15.0);
  EXPECT_LE(amplitude, std::abs(h) * (1.0 + 1e-12));
  EXPECT_GE(amplitude, std::abs(h) * std::cos(w * T / 2.0) - 1e-12);
}

}  // namespace
}  // namespace frlq
