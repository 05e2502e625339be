// Tests of the plant/controller interconnection (control/closed_loop.h).
#include "control/closed_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/controller.h"
#include "core/input_error.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/simulation.h"
#include "linear/step_metrics.h"
#include "model/mechanical_network.h"
#include "testing/iibm.h"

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

// ---- hidden modes (ClassifyLoop) ----

// A carriage of mass m pushed by a ground-mounted actuator (force u) and riding through a
// viscous bearing b on a free base of mass M: x'' = (u - b (x' - xb'))/m, xb'' = b (x' - xb')/M.
// The base position xb appears nowhere (A e_xb = 0) and the loop measures x only: a pole at 0
// that no output sees; M xb' - b (x - xb) is conserved whatever u is: no input moves it either.
StateSpace MakeFreeBasePlant(double m, double M, double b) {
  Eigen::MatrixXd A(4, 4), B(4, 1), C(2, 4);
  A << 0, 1, 0, 0,          //
      0, -b / m, 0, b / m,  //
      0, 0, 0, 1,           //
      0, b / M, 0, -b / M;
  B << 0, 1 / m, 0, 0;
  C << 1, 0, 0, 0, 0, 1, 0, 0;
  StateSpace plant = MakeStateSpace(A, B, C);
  plant.state_names = {"carriage_position_m", "carriage_velocity_m_s", "base_position_m",
                       "base_velocity_m_s"};
  plant.input_names = {"command"};
  plant.output_names = {"carriage_position_m", "carriage_velocity_m_s"};
  return plant;
}

// Rounding of the 4-state eigen problem and of the null-vector SVD.
constexpr double kShapeTolerance = 1e-8;

TEST(ClosedLoopHiddenModesTest, FreeBasePositionIsHiddenNotUnstable) {
  const StateSpace plant = MakeFreeBasePlant(15.0, 180.0, 76.0);
  const PdGains gains{4000.0, 300.0};
  for (const bool sampled : {false, true}) {
    StateSpace controller = MakePdController(gains);
    if (sampled) {
      controller =
          DiscretizeController(controller, 2000.0, ControllerDiscretization::kZeroOrderHold);
    }
    const ClosedLoop loop = CloseLoop(plant, controller);
    SCOPED_TRACE(sampled ? "sampled" : "continuous");
    // The poles alone are marginal: a pole at s = 0 (z = 1).
    EXPECT_EQ(ClassifyPoles(loop.poles, loop.system.sample_time_s, 1e-9).stability,
              LoopStability::kMarginallyStable);
    ASSERT_EQ(loop.stability, LoopStability::kStableWithHiddenModes) << loop.message;
    EXPECT_TRUE(loop.is_input_output_stable());
    EXPECT_FALSE(loop.is_stable());
    EXPECT_LT(loop.spectral_abscissa, sampled ? 1.0 : 0.0);
    ASSERT_EQ(loop.hidden_modes.size(), 1u) << loop.message;
    const HiddenMode& mode = loop.hidden_modes[0];
    EXPECT_NEAR(std::abs(mode.pole - std::complex<double>(sampled ? 1.0 : 0.0, 0.0)), 0.0, 1e-9);
    EXPECT_TRUE(mode.uncontrollable);
    EXPECT_TRUE(mode.unobservable);
    // Shape: the base alone, shifted.
    ASSERT_EQ(mode.shape.size(), 4);
    EXPECT_NEAR(std::abs(mode.shape[2]), 1.0, kShapeTolerance);
    EXPECT_NE(mode.description.find("base_position_m"), std::string::npos) << mode.description;
    EXPECT_NE(loop.message.find("hidden"), std::string::npos) << loop.message;
  }
}

TEST(ClosedLoopHiddenModesTest, MeasuredButUnmovedBaseIsHiddenAsUncontrollableOnly) {
  // Same plant with the base position as the performance output: an output sees the mode, but
  // no input moves it (the momentum balance holds whatever u is): still hidden, observable.
  StateSpace plant = MakeFreeBasePlant(15.0, 180.0, 76.0);
  plant.C.conservativeResize(3, 4);
  plant.C.row(2) << 0, 0, 1, 0;
  plant.D.setZero(3, 1);
  plant.output_names.push_back("base_position_m");
  FeedbackSignals signals;
  signals.performance_output = "base_position_m";
  const ClosedLoop seen = CloseLoop(plant, MakePdController({4000.0, 300.0}), signals);
  ASSERT_EQ(seen.stability, LoopStability::kStableWithHiddenModes) << seen.message;
  ASSERT_EQ(seen.hidden_modes.size(), 1u);
  EXPECT_TRUE(seen.hidden_modes[0].uncontrollable);
  EXPECT_FALSE(seen.hidden_modes[0].unobservable);

  // Pushing the base too (u also acts on it) does not move the mode either: with one input,
  // (M vb - b (x - xb)) - 0.3 (m v + b (x - xb)) is conserved. (A marginal mode the loop
  // moves and sees: DoubleIntegratorWithoutFeedbackIsMarginal and the kVisible draws below.)
  plant.B(3, 0) = 0.3 / 180.0;
  const ClosedLoop pushed = CloseLoop(plant, MakePdController({4000.0, 300.0}), signals);
  EXPECT_EQ(pushed.stability, LoopStability::kStableWithHiddenModes) << pushed.message;
}

// Random loops with a planted hidden block. Visible part: random stable (A11, B1, C1); hidden
// part A22 with poles on the boundary (0, or ±jω), placed either as uncontrollable
// (A = [A11 A12; 0 A22], B = [B1; 0]) or unobservable (A = [A11 0; A21 A22], C = [C1 0]); then a
// random orthogonal change of coordinates and a random overall time scale 10^[-2, 4] so that
// nothing is aligned with the axes or of unit size.
struct PlantedLoop {
  StateSpace loop;
  Eigen::VectorXcd hidden_poles;
};

Eigen::MatrixXd RandomOrthogonal(Eigen::Index n, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd X(n, n);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = normal(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
}

enum class Planting { kUncontrollable, kUnobservable, kVisible, kHiddenUnstable };

PlantedLoop MakePlantedLoop(std::mt19937& rng, Planting planting, double sample_time_s) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Index n1 = 3 + static_cast<Eigen::Index>(uniform(rng) * 4);  // 3..6
  const bool oscillatory = uniform(rng) < 0.5;
  const Eigen::Index n2 = oscillatory ? 2 : 1;
  const double scale = std::pow(10.0, -2.0 + 6.0 * uniform(rng));
  // Visible part: stable by construction (shifted left of its spectral abscissa).
  Eigen::MatrixXd A11(n1, n1);
  for (Eigen::Index i = 0; i < A11.size(); ++i) A11.data()[i] = normal(rng);
  const double abscissa = Eigen::EigenSolver<Eigen::MatrixXd>(A11).eigenvalues().real().maxCoeff();
  A11 -= (abscissa + 0.5 + uniform(rng)) * Eigen::MatrixXd::Identity(n1, n1);
  Eigen::MatrixXd A22(n2, n2);
  Eigen::VectorXcd hidden(n2);
  if (oscillatory) {
    const double w = 0.5 + 2.0 * uniform(rng);
    A22 << 0, w, -w, 0;
    hidden << std::complex<double>(0, w), std::complex<double>(0, -w);
  } else {
    A22 << (planting == Planting::kHiddenUnstable ? 0.7 : 0.0);
    hidden << A22(0, 0);
  }
  if (oscillatory && planting == Planting::kHiddenUnstable) {
    A22 += 0.7 * Eigen::MatrixXd::Identity(2, 2);
    hidden.array() += 0.7;
  }
  const Eigen::Index n = n1 + n2, m = 2, p = 3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B(n, m), C(p, n);
  for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(rng);
  for (Eigen::Index i = 0; i < C.size(); ++i) C.data()[i] = normal(rng);
  A.topLeftCorner(n1, n1) = A11;
  A.bottomRightCorner(n2, n2) = A22;
  Eigen::MatrixXd coupling(n1, n2);
  for (Eigen::Index i = 0; i < coupling.size(); ++i) coupling.data()[i] = normal(rng);
  if (planting == Planting::kUnobservable) {
    A.bottomLeftCorner(n2, n1) = coupling.transpose();
    C.rightCols(n2).setZero();
  } else if (planting != Planting::kVisible) {
    A.topRightCorner(n1, n2) = coupling;
    B.bottomRows(n2).setZero();
  }
  // kVisible keeps B2 and C2 random: the marginal block is moved and seen.
  const Eigen::MatrixXd Q = RandomOrthogonal(n, rng);
  PlantedLoop planted;
  planted.loop = MakeStateSpace(scale * Q * A * Q.transpose(), scale * Q * B, C * Q.transpose());
  planted.hidden_poles = scale * hidden;
  if (sample_time_s > 0.0) {
    planted.loop = DiscretizeZeroOrderHold(planted.loop, sample_time_s / scale);
    planted.hidden_poles = (planted.hidden_poles * (sample_time_s / scale)).array().exp();
  }
  return planted;
}

constexpr int kRandomDraws = 20;
// Hidden poles are recovered from a similarity-transformed block: rounding of a well-conditioned
// n <= 8 eigenproblem, relative to the time scale.
constexpr double kHiddenPoleTolerance = 1e-7;

TEST(ClosedLoopHiddenModesTest, RandomPlantedHiddenModesAreFoundAndVisibleOnesAreNot) {
  std::mt19937 rng(20261217);
  for (const double T : {0.0, 0.1}) {
    for (const Planting planting : {Planting::kUncontrollable, Planting::kUnobservable,
                                    Planting::kVisible, Planting::kHiddenUnstable}) {
      for (int draw = 0; draw < kRandomDraws; ++draw) {
        const PlantedLoop planted = MakePlantedLoop(rng, planting, T);
        SCOPED_TRACE("T = " + std::to_string(T) + ", planting " +
                     std::to_string(static_cast<int>(planting)) + ", draw " + std::to_string(draw));
        const PoleClassification c = ClassifyLoop(planted.loop);
        if (planting == Planting::kVisible) {
          EXPECT_EQ(c.stability, LoopStability::kMarginallyStable) << c.message;
          continue;
        }
        if (planting == Planting::kHiddenUnstable) {
          EXPECT_EQ(c.stability, LoopStability::kUnstable) << c.message;
          EXPECT_EQ(c.hidden_modes.size(), static_cast<std::size_t>(planted.hidden_poles.size()));
          continue;
        }
        ASSERT_EQ(c.stability, LoopStability::kStableWithHiddenModes) << c.message;
        ASSERT_EQ(c.hidden_modes.size(), static_cast<std::size_t>(planted.hidden_poles.size()))
            << c.message;
        const double pole_scale = std::max(1.0, std::abs(planted.hidden_poles[0]));
        for (const HiddenMode& mode : c.hidden_modes) {
          double nearest = std::numeric_limits<double>::infinity();
          for (Eigen::Index k = 0; k < planted.hidden_poles.size(); ++k) {
            nearest = std::min(nearest, std::abs(mode.pole - planted.hidden_poles[k]));
          }
          EXPECT_LE(nearest, kHiddenPoleTolerance * pole_scale) << mode.description;
          EXPECT_EQ(mode.uncontrollable, planting == Planting::kUncontrollable);
          if (planting == Planting::kUnobservable) EXPECT_TRUE(mode.unobservable);
          // Property: the shape is a unit right eigenvector.
          const Eigen::MatrixXcd A = planted.loop.A.cast<std::complex<double>>();
          const double residual = (A * mode.shape - mode.pole * mode.shape).norm();
          EXPECT_NEAR(mode.shape.norm(), 1.0, 1e-12);
          EXPECT_LE(residual, kHiddenPoleTolerance * std::max(1.0, planted.loop.A.norm()));
        }
        EXPECT_LT(T > 0 ? c.spectral_abscissa - 1.0 : c.spectral_abscissa, 0.0);
      }
    }
  }
}

TEST(ClosedLoopHiddenModesTest, FreeFloatingStructureAsPrintedIsEvaluable) {
  // The shipped axis problem's structure as the paper prints it (not tied to ground): the
  // beams' common position is a closed-loop pole at 0 that a PD loop on the carriage neither
  // moves nor sees. Continuous and sampled (1 kHz) loops.
  const StateSpace plant =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model_free_structure.yaml"))
          .AssembleStateSpace();
  FeedbackSignals signals;
  signals.position_output = "carriage_position_m";
  signals.velocity_output = "carriage_velocity_m_s";
  for (const bool sampled : {false, true}) {
    SCOPED_TRACE(sampled ? "sampled" : "continuous");
    StateSpace controller = MakePdController({30.0, 1.0});
    if (sampled) {
      controller =
          DiscretizeController(controller, 1000.0, ControllerDiscretization::kZeroOrderHold);
    }
    const ClosedLoop loop = CloseLoop(plant, controller, signals);
    EXPECT_NE(ClassifyPoles(loop.poles, loop.system.sample_time_s, 1e-9).stability,
              LoopStability::kStable);
    ASSERT_EQ(loop.stability, LoopStability::kStableWithHiddenModes) << loop.message;
    ASSERT_GE(loop.hidden_modes.size(), 1u);
    for (const HiddenMode& mode : loop.hidden_modes) {
      EXPECT_NE(mode.description.find("beam"), std::string::npos) << mode.description;
    }
  }
}

TEST(ClosedLoopHiddenModesTest, StrictlyStableLoopHasNoHiddenModesReported) {
  const ClosedLoop loop = CloseLoop(MakeSecondOrderPlant(25.0, 9.0), MakePdController({50, 2}));
  EXPECT_EQ(loop.stability, LoopStability::kStable);
  EXPECT_TRUE(loop.hidden_modes.empty());
}

}  // namespace
}  // namespace frlq
