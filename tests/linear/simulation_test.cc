#include "linear/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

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

// Reference: step w_{k+1} = Phi w_k one by one.
Eigen::MatrixXd SteppedOutputs(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& w0,
                               const Eigen::MatrixXd& C, Eigen::Index N) {
  Eigen::MatrixXd y(N, C.rows());
  Eigen::VectorXd w = w0;
  for (Eigen::Index k = 0; k < N; ++k) {
    y.row(k) = (C * w).transpose();
    w = Phi * w;
  }
  return y;
}

// Blocked propagation reassociates the same products; on contractions the difference from
// stepping is a few hundred eps of the output scale (log2 B + N/B products per sample).
constexpr double kBlockedRelativeTol = 1e-12;

// Property over 20 random stable systems whose sizes cover every kernel (fixed 8, 16, 32 and
// dynamic; 1..5 outputs) and sample counts from 1 to 3000.
TEST(AutonomousOutputPropagatorTest, MatchesSteppingOnRandomStableSystems) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> size(1, 40), outputs(1, 5), samples(1, 3000);
  AutonomousOutputPropagator propagator;  // reused across draws of different sizes
  for (int draw = 0; draw < 20; ++draw) {
    const Eigen::Index m = draw < 4 ? std::vector<int>{8, 16, 32, 37}[draw] : size(rng);
    const Eigen::Index p = outputs(rng), N = samples(rng);
    Eigen::MatrixXd Phi = Eigen::MatrixXd::Random(m, m);
    const double radius = Phi.eigenvalues().cwiseAbs().maxCoeff();
    Phi *= 0.999 / radius;  // spectral radius 0.999: slow decay, long transients
    const Eigen::VectorXd w0 = Eigen::VectorXd::Random(m);
    const Eigen::MatrixXd C = Eigen::MatrixXd::Random(p, m);
    propagator.Run(Phi, w0, C, N);
    const Eigen::MatrixXd expected = SteppedOutputs(Phi, w0, C, N);
    const double scale = expected.cwiseAbs().maxCoeff();
    for (Eigen::Index i = 0; i < p; ++i) {
      ASSERT_EQ(propagator.output(i).size(), N);
      EXPECT_LE((propagator.output(i) - expected.col(i)).cwiseAbs().maxCoeff(),
                kBlockedRelativeTol * scale)
          << "draw " << draw << " m " << m << " p " << p << " N " << N;
    }
  }
}

// Analytic: a defective (Jordan) block, the case a modal form cannot handle. The discrete
// double integrator [1 1; 0 1] from w0 = [0; 1] gives y_k = k exactly (integers are exact in
// floating point, so any reassociation must reproduce them bit for bit).
TEST(AutonomousOutputPropagatorTest, DefectiveJordanBlockGivesExactRamp) {
  Eigen::MatrixXd Phi(2, 2);
  Phi << 1.0, 1.0, 0.0, 1.0;
  AutonomousOutputPropagator propagator;
  propagator.Run(Phi, Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(1.0, 0.0), 1501);
  for (Eigen::Index k = 0; k < 1501; ++k) EXPECT_EQ(propagator.output(0)[k], double(k));
}

// Analytic: a scalar decay a^k.
TEST(AutonomousOutputPropagatorTest, ScalarDecayIsGeometric) {
  const double a = 0.99;
  AutonomousOutputPropagator propagator;
  propagator.Run(Eigen::MatrixXd::Constant(1, 1, a), Eigen::VectorXd::Constant(1, 2.0),
                 Eigen::MatrixXd::Constant(1, 1, 1.0), 700);
  for (Eigen::Index k = 0; k < 700; ++k) {
    EXPECT_NEAR(propagator.output(0)[k], 2.0 * std::pow(a, k), 1e-13 * 2.0);
  }
}

TEST(AutonomousOutputPropagatorTest, RejectsInconsistentSizes) {
  AutonomousOutputPropagator propagator;
  EXPECT_THROW(propagator.Run(Eigen::MatrixXd::Identity(3, 2), Eigen::VectorXd::Zero(3),
                              Eigen::MatrixXd::Zero(1, 3), 10),
               ContractError);
  EXPECT_THROW(propagator.Run(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(3),
                              Eigen::MatrixXd::Zero(1, 3), 0),
               ContractError);
}

}  // namespace
}  // namespace frlq
