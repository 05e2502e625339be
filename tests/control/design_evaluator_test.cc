// Tests of the fast design evaluator (control/design_evaluator.h).
#include "control/design_evaluator.h"
#include "control/problem_settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "control/closed_loop.h"
#include "control/margins.h"
#include "linear/simulation.h"
#include "linear/step_metrics.h"
#include "model/mechanical_network.h"
#include "testing/iibm.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// The evaluator's blocked propagation of the loop with the reference as a state and the generic
// CloseLoop + SimulateStep path compute the same loop with the products associated differently;
// they agree to rounding (a few hundred eps of the travel over 1501 samples).
constexpr double kPathAgreement = 1e-10;

class DesignEvaluatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { problem_ = new Problem(testing::LoadIibmProblem()); }
  static void TearDownTestSuite() {
    delete problem_;
    problem_ = nullptr;
  }
  static Problem* problem_;
};
Problem* DesignEvaluatorTest::problem_ = nullptr;

TEST_F(DesignEvaluatorTest, StepMatchesGenericClosedLoopOnTruthModel) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  EvaluationOptions options;
  options.record_time_series = true;
  const DesignEvaluator evaluator(truth, problem_->DefaultDesignModel(), problem_->spec, options);
  const DesignEvaluation e = evaluator.Evaluate(MakePaperWeights());
  ASSERT_TRUE(e.evaluated()) << e.message;

  const StateSpace sampled_controller =
      DiscretizeController(e.controller, options.servo_rate_hz, options.discretization);
  const ClosedLoop loop = CloseLoop(truth, sampled_controller, options.signals);
  ASSERT_TRUE(loop.is_stable()) << loop.message;
  const SimulationResult sim = SimulateStep(loop.system, problem_->spec.travel_m, options.horizon_s,
                                            1.0 / options.servo_rate_hz);
  ASSERT_EQ(sim.time_s.size(), e.time_s.size());
  for (Eigen::Index k = 0; k < sim.time_s.size(); ++k) {
    ASSERT_NEAR(e.position_m[k], sim.outputs(ClosedLoopPorts::kPosition, k),
                kPathAgreement * problem_->spec.travel_m)
        << "k = " << k;
    ASSERT_NEAR(e.command[k], sim.outputs(ClosedLoopPorts::kCommand, k),
                kPathAgreement * (1.0 + std::abs(sim.outputs(ClosedLoopPorts::kCommand, k))));
  }
}

// Both controller implementations, on the raw and on the calibrated model (whose modal form
// the former evaluator rejected as too ill-conditioned), agree with the generic CloseLoop +
// SimulateStep path; margins agree with ComputeLoopMargins (both exact: refined on the exact
// loop, through different grids).
TEST_F(DesignEvaluatorTest, EveryModeAndDefectivePlantMatchGenericPathAndExactMargins) {
  const StateSpace raw = problem_->truth.AssembleStateSpace();
  const StateSpace calibrated =
      LoadProblem(testing::IibmProblemDirectory(),
                  std::string(FRLQ_SOURCE_DIR) + "/results/identify_iibm/calibrated_parameters.yaml")
          .truth.AssembleStateSpace();
  for (const ControllerImplementation implementation :
       {ControllerImplementation::kSampledData, ControllerImplementation::kContinuous}) {
    for (const StateSpace* plant : {&raw, &calibrated}) {
      EvaluationOptions options;
      options.implementation = implementation;
      options.record_time_series = true;
      options.compute_margins = true;
      const DesignEvaluator evaluator(*plant, problem_->DefaultDesignModel(), problem_->spec,
                                      options);
      const DesignEvaluation e = evaluator.Evaluate(MakePaperWeights());
      ASSERT_TRUE(e.evaluated()) << e.message;
      const bool sampled = implementation == ControllerImplementation::kSampledData;
      const StateSpace controller =
          sampled ? DiscretizeController(e.controller, options.servo_rate_hz,
                                         options.discretization)
                  : e.controller;
      const ClosedLoop loop = CloseLoop(*plant, controller, options.signals);
      ASSERT_TRUE(loop.is_stable()) << loop.message;
      const SimulationResult sim = SimulateStep(loop.system, problem_->spec.travel_m,
                                                options.horizon_s, 1.0 / options.servo_rate_hz);
      ASSERT_EQ(sim.time_s.size(), e.time_s.size());
      for (Eigen::Index k = 0; k < sim.time_s.size(); ++k) {
        ASSERT_NEAR(e.position_m[k], sim.outputs(ClosedLoopPorts::kPosition, k),
                    kPathAgreement * problem_->spec.travel_m)
            << ToString(implementation) << " k = " << k;
      }
      ASSERT_TRUE(e.margins.has_value());
      const LoopMargins reference =
          ComputeLoopMargins(*plant, controller, options.signals, options.margins);
      EXPECT_NEAR(e.margins->phase_margin_deg, reference.phase_margin_deg,
                  1e-8 * std::abs(reference.phase_margin_deg));
      EXPECT_NEAR(e.margins->peak_sensitivity, reference.peak_sensitivity,
                  1e-8 * reference.peak_sensitivity);
      EXPECT_NEAR(e.margins->disk_margin, reference.disk_margin, 1e-8 * reference.disk_margin);
      if (std::isfinite(reference.gain_margin)) {
        EXPECT_NEAR(e.margins->gain_margin, reference.gain_margin, 1e-8 * reference.gain_margin);
      }
    }
  }
}

// Property: over seeded random first-order weights, in both implementations on the raw and
// the calibrated model, the evaluator's margins (plant responses and evaluation points
// precomputed on its grid, the one-state controller's grid response in closed form) agree with
// ComputeLoopMargins (the controller through ControllerFrequencyResponse at every point, its
// own grid). Both are refined on the exact loop, so they agree to the refinement tolerance.
TEST_F(DesignEvaluatorTest, MarginsAgreeWithTheGenericPathOnRandomDesigns) {
  constexpr double kMarginAgreement = 1e-8;  // relative; refinement tolerance 1e-10 in log w
  const StateSpace raw = problem_->truth.AssembleStateSpace();
  const StateSpace calibrated =
      LoadProblem(testing::IibmProblemDirectory(),
                  std::string(FRLQ_SOURCE_DIR) + "/results/identify_iibm/calibrated_parameters.yaml")
          .truth.AssembleStateSpace();
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0;
  for (const ControllerImplementation implementation :
       {ControllerImplementation::kSampledData, ControllerImplementation::kContinuous}) {
    for (const StateSpace* plant : {&raw, &calibrated}) {
      EvaluationOptions options;
      options.implementation = implementation;
      options.compute_margins = true;
      const DesignEvaluator evaluator(*plant, problem_->DefaultDesignModel(), problem_->spec,
                                      options);
      for (int draw = 0; draw < 5; ++draw) {
        const double alpha = 0.005 * std::pow(10.0, unit(rng));
        const double beta = 0.1 + 0.4 * unit(rng);
        const double q = 100.0 * std::pow(100.0, unit(rng));
        const DesignEvaluation e = evaluator.Evaluate(MakeFirstOrderWeights(alpha, beta, 1.0, q));
        if (!e.evaluated()) continue;  // unstable on this plant: no margins to compare
        const bool sampled = implementation == ControllerImplementation::kSampledData;
        const StateSpace controller =
            sampled ? DiscretizeController(e.controller, options.servo_rate_hz,
                                           options.discretization)
                    : e.controller;
        ASSERT_EQ(controller.num_states(), 1);  // the closed-form grid path is the one tested
        ASSERT_TRUE(e.margins.has_value());
        const LoopMargins reference =
            ComputeLoopMargins(*plant, controller, options.signals, options.margins);
        SCOPED_TRACE(std::string(ToString(implementation)) + " draw " + std::to_string(draw));
        EXPECT_NEAR(e.margins->phase_margin_deg, reference.phase_margin_deg,
                    kMarginAgreement * std::abs(reference.phase_margin_deg));
        EXPECT_NEAR(e.margins->peak_sensitivity, reference.peak_sensitivity,
                    kMarginAgreement * reference.peak_sensitivity);
        EXPECT_NEAR(e.margins->disk_margin, reference.disk_margin,
                    kMarginAgreement * reference.disk_margin);
        if (std::isfinite(reference.gain_margin)) {
          EXPECT_NEAR(e.margins->gain_margin, reference.gain_margin,
                      kMarginAgreement * reference.gain_margin);
        }
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 10);  // most random designs are stable on both plants
}

TEST_F(DesignEvaluatorTest, DisturbanceAmplitudeEqualsSimulatedSteadyState) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  // The problem's disturbance tests (spec.yaml), with a larger command amplitude.
  EvaluationOptions options = WithProblemSettings(EvaluationOptions{}, problem_->spec);
  options.forward_disturbance_amplitude = 2.0;
  const DesignEvaluator evaluator(truth, problem_->DefaultDesignModel(), problem_->spec, options);
  const DesignEvaluation e = evaluator.EvaluatePd(40.0, 1.5);
  ASSERT_TRUE(e.evaluated()) << e.message;
  const ClosedLoop loop = CloseLoop(
      truth, DiscretizeController(e.controller, options.servo_rate_hz, options.discretization));
  const double T = 1.0 / options.servo_rate_hz;
  const Eigen::Index N = 8001;  // 8 s; the slowest mode of this loop decays well before 6 s
  for (const Eigen::Index port :
       {ClosedLoopPorts::kPositionDisturbance, ClosedLoopPorts::kForwardDisturbance}) {
    const double amplitude = port == ClosedLoopPorts::kPositionDisturbance
                                 ? options.position_disturbance_amplitude_m
                                 : options.forward_disturbance_amplitude;
    Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(4, N);
    inputs.row(port) =
        SinusoidSamples(amplitude, options.disturbance_frequency_rad_s, 0.0, T, N).transpose();
    const SimulationResult sim = SimulateInputSequence(loop.system, inputs, T);
    const double simulated =
        SteadyStateAmplitude(sim.time_s, sim.outputs.row(ClosedLoopPorts::kPosition), 6.0);
    const double predicted = port == ClosedLoopPorts::kPositionDisturbance
                                 ? e.position_disturbance_response_m
                                 : e.forward_disturbance_response_m;
    // The sampled loop's response at the samples is exactly |T(e^{jωT})|·A in steady state;
    // reading the peak from samples 1 ms apart underestimates it by at most 1 - cos(ωT/2)
    // ≈ 1.6e-4. The structure modes (b_b = 3e-4 N·s/m, near 36 rad/s) are so lightly damped
    // that their transient is still ~0.1 % of the response after 6 s: allow 1 %.
    EXPECT_NEAR(simulated, predicted, 1e-2 * predicted) << "port " << port;
  }
  EXPECT_NEAR(e.position_disturbance_response_counts,
              e.position_disturbance_response_m * problem_->spec.counts_per_metre, 1e-9);
}

TEST_F(DesignEvaluatorTest, PdBaselineGoesThroughTheSameCode) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  const DesignEvaluator evaluator(truth, problem_->DefaultDesignModel(), problem_->spec,
                                  WithProblemSettings(EvaluationOptions{}, problem_->spec));
  const DesignEvaluation pd = evaluator.EvaluatePd(40.0, 1.5);
  const DesignEvaluation generic =
      evaluator.EvaluateController(MakePdController({40.0, 1.5}), "pd");
  ASSERT_TRUE(pd.evaluated()) << pd.message;
  EXPECT_EQ(pd.status, generic.status);
  EXPECT_DOUBLE_EQ(pd.step.peak_value, generic.step.peak_value);
  EXPECT_DOUBLE_EQ(pd.position_disturbance_response_m, generic.position_disturbance_response_m);
  ASSERT_TRUE(pd.margins.has_value());
  EXPECT_DOUBLE_EQ(pd.margins->phase_margin_deg, generic.margins->phase_margin_deg);
}

TEST_F(DesignEvaluatorTest, SampledDesignModelLoopApproachesContinuous) {
  const StateSpace design = problem_->DefaultDesignModel();
  const StateSpace plant = MakeMeasuredDesignPlant(design);
  EvaluationOptions sampled_options = WithProblemSettings(EvaluationOptions{}, problem_->spec);
  sampled_options.servo_rate_hz = 5000.0;
  EvaluationOptions continuous_options = sampled_options;
  continuous_options.implementation = ControllerImplementation::kContinuous;
  const DesignEvaluation sampled =
      DesignEvaluator(plant, design, problem_->spec, sampled_options).Evaluate(MakePaperWeights());
  const DesignEvaluation continuous =
      DesignEvaluator(plant, design, problem_->spec, continuous_options)
          .Evaluate(MakePaperWeights());
  ASSERT_TRUE(sampled.evaluated() && continuous.evaluated());
  ASSERT_TRUE(sampled.step.settling_time_absolute_s && continuous.step.settling_time_absolute_s);
  // At 5 kHz the hold acts as a 0.1 ms delay: settling times within 2 ms, disturbance
  // responses within 1 %.
  EXPECT_NEAR(*sampled.step.settling_time_absolute_s, *continuous.step.settling_time_absolute_s,
              2e-3);
  EXPECT_NEAR(sampled.position_disturbance_response_m, continuous.position_disturbance_response_m,
              1e-2 * continuous.position_disturbance_response_m);
}

TEST_F(DesignEvaluatorTest, UnstableLoopAndFailedSynthesisHaveExplicitStatus) {
  const StateSpace design = problem_->DefaultDesignModel();
  const DesignEvaluator evaluator(MakeMeasuredDesignPlant(design), design, problem_->spec);
  // Kd·b·T far above 2: the sampled velocity loop is unstable at 1 kHz.
  const DesignEvaluation unstable = evaluator.EvaluatePd(100.0, 500.0);
  EXPECT_EQ(unstable.status, EvaluationStatus::kUnstable);
  EXPECT_EQ(unstable.stability, LoopStability::kUnstable);
  EXPECT_NE(unstable.message.find("unstable"), std::string::npos) << unstable.message;
  EXPECT_GT(unstable.spectral_abscissa, 1.0);

  FrlqWeights bad = MakePaperWeights();
  std::get<FirstOrderWeightSection>(bad.input.sections[0]).alpha_s = 0.5;  // alpha > beta
  const DesignEvaluation failed = evaluator.Evaluate(bad);
  EXPECT_EQ(failed.status, EvaluationStatus::kSynthesisFailed);
  EXPECT_FALSE(failed.message.empty());
}

TEST_F(DesignEvaluatorTest, ConcurrentEvaluationsGiveIdenticalResults) {
  const StateSpace truth = problem_->truth.AssembleStateSpace();
  const DesignEvaluator evaluator(truth, problem_->DefaultDesignModel(), problem_->spec);
  const DesignEvaluation reference = evaluator.Evaluate(MakePaperWeights(0.02, 0.2, 1.0, 500.0));
  std::vector<double> peaks(4, 0.0);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] {
      for (int repeat = 0; repeat < 20; ++repeat) {
        peaks[i] = evaluator.Evaluate(MakePaperWeights(0.02, 0.2, 1.0, 500.0)).step.peak_value;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (double peak : peaks) EXPECT_EQ(peak, reference.step.peak_value);
}

TEST_F(DesignEvaluatorTest, PaperDesignOnDesignModelIsStable) {
  const StateSpace design = problem_->DefaultDesignModel();
  const DesignEvaluator evaluator(MakeMeasuredDesignPlant(design), design, problem_->spec);
  const DesignEvaluation e = evaluator.Evaluate(MakePaperWeights());
  ASSERT_TRUE(e.evaluated()) << e.message;
  ASSERT_TRUE(e.margins.has_value());
  EXPECT_EQ(e.margins->closed_loop_stability, LoopStability::kStable);
  // LQ loops broken at the plant input have at least 60° phase margin in continuous time (the
  // weighting and the 1 kHz hold erode it a little; 45° is a safe floor).
  EXPECT_GT(e.margins->phase_margin_deg, 45.0);
  // Measured: the paper design overshoots by about 2.2 % on the rounded design model sampled at
  // 1 kHz (the paper reports none on the 13th-order model); it stays within the 5 % spec.
  EXPECT_LT(e.step.overshoot_fraction, problem_->spec.overshoot_fraction_max);
}

// The stability verdict comes from the closed loop in controller-Hessenberg coordinates
// (RealEigenvalueSolver on an orthogonally similar matrix); it must give the poles of the dense
// loop (Eigen::EigenSolver on CloseLoop's A, the former path) on random designs: 24 seeded FRLQ
// weight draws and 8 random controllers of 0..3 states, both modes, raw and calibrated plant.
// Tolerance: both are backward stable on matrices of norm ~1e3 (continuous) or ~10 (sampled);
// measured agreement below 1e-12 relative to the loop's norm.
TEST_F(DesignEvaluatorTest, StructuredStabilityVerdictMatchesDenseEigenvalues) {
  const StateSpace raw = problem_->truth.AssembleStateSpace();
  const StateSpace calibrated =
      LoadProblem(testing::IibmProblemDirectory(),
                  std::string(FRLQ_SOURCE_DIR) + "/results/identify_iibm/calibrated_parameters.yaml")
          .truth.AssembleStateSpace();
  std::mt19937 rng(1217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  int compared = 0;
  for (const ControllerImplementation implementation :
       {ControllerImplementation::kSampledData, ControllerImplementation::kContinuous}) {
    const bool sampled = implementation == ControllerImplementation::kSampledData;
    for (const StateSpace* plant : {&raw, &calibrated}) {
      EvaluationOptions options;
      options.implementation = implementation;
      options.compute_margins = false;
      options.record_poles = true;
      const DesignEvaluator evaluator(*plant, problem_->DefaultDesignModel(), problem_->spec,
                                      options);
      for (int draw = 0; draw < 8; ++draw) {
        DesignEvaluation e;
        if (draw < 6) {
          const double alpha = std::pow(10.0, -3.0 + 2.0 * unit(rng));
          const double q = std::pow(10.0, 1.0 + 4.0 * unit(rng));
          e = evaluator.Evaluate(MakePaperWeights(alpha, alpha * (1.5 + 10.0 * unit(rng)), 1.0, q));
        } else {
          const int nc = static_cast<int>(4 * unit(rng));
          StateSpace c = MakeStateSpace(
              -10.0 * Eigen::MatrixXd::Identity(nc, nc) +
                  Eigen::MatrixXd::NullaryExpr(nc, nc, [&] { return normal(rng); }),
              Eigen::MatrixXd::NullaryExpr(nc, 3, [&] { return normal(rng); }),
              Eigen::MatrixXd::NullaryExpr(1, nc, [&] { return normal(rng); }),
              Eigen::MatrixXd::NullaryExpr(1, 3, [&] { return 5.0 * normal(rng); }));
          e = evaluator.EvaluateController(c, "random");
        }
        if (e.status == EvaluationStatus::kSynthesisFailed) continue;
        const StateSpace controller =
            sampled ? DiscretizeController(e.controller, options.servo_rate_hz,
                                           options.discretization)
                    : e.controller;
        const ClosedLoop loop = CloseLoop(*plant, controller, options.signals);
        const Eigen::MatrixXd& A = loop.system.A;
        const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
        ASSERT_EQ(e.closed_loop_poles.size(), dense.size());
        const double tolerance = 1e-10 * A.norm();
        std::vector<bool> used(static_cast<std::size_t>(dense.size()), false);
        double dense_measure = -1e300, worst = 0.0;
        for (Eigen::Index i = 0; i < dense.size(); ++i) {
          dense_measure = std::max(dense_measure, sampled ? std::abs(dense[i]) : dense[i].real());
          std::size_t best = 0;
          double distance = 1e300;
          for (Eigen::Index j = 0; j < dense.size(); ++j) {
            const double d = std::abs(e.closed_loop_poles[j] - dense[i]);
            if (!used[static_cast<std::size_t>(j)] && d < distance) {
              distance = d;
              best = static_cast<std::size_t>(j);
            }
          }
          used[best] = true;
          worst = std::max(worst, distance);
        }
        EXPECT_LE(worst, tolerance) << ToString(implementation) << " draw " << draw;
        if (e.stability == LoopStability::kStable) {
          EXPECT_NEAR(e.spectral_abscissa, dense_measure, tolerance) << draw;
        } else {
          // A loop that is not stable gets its spectral value from the Kalman decomposition of
          // the whole loop (CloseLoop, the slow path), which measures what the inputs and outputs
          // see, not the largest dense pole (clang -O1 sanitizer build, sampled draw 6: 0.216
          // against a dense 76.3 on a loop with ||A|| = 5e9); the verdict must agree.
          EXPECT_GE(dense_measure, (sampled ? 1.0 : 0.0) - tolerance) << draw;
        }
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 28);
}

// Issue 11, item 8: the structure as the paper prints it (not tied to ground) has a closed-loop
// pole at 0 that the loop neither moves nor sees. The evaluator reports it and evaluates the
// design (metrics, verdict) instead of refusing it as unstable; in both controller modes.
TEST_F(DesignEvaluatorTest, FreeFloatingStructureIsEvaluatedWithHiddenModeReported) {
  const StateSpace plant =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model_free_structure.yaml"))
          .AssembleStateSpace();
  for (const ControllerImplementation implementation :
       {ControllerImplementation::kSampledData, ControllerImplementation::kContinuous}) {
    SCOPED_TRACE(ToString(implementation));
    EvaluationOptions options;
    options.implementation = implementation;
    options.signals.position_output = "carriage_position_m";
    options.signals.velocity_output = "carriage_velocity_m_s";
    options.signals.performance_output = "carriage_position_m";
    options.compute_margins = false;
    const DesignEvaluator evaluator(plant, problem_->DefaultDesignModel(), problem_->spec,
                                    options);
    const DesignEvaluation e = evaluator.EvaluatePd(30.0, 1.0);
    ASSERT_TRUE(e.evaluated()) << e.message;
    EXPECT_EQ(e.stability, LoopStability::kStableWithHiddenModes) << e.message;
    EXPECT_NE(e.message.find("hidden"), std::string::npos) << e.message;
    EXPECT_TRUE(std::isfinite(e.step.overshoot_fraction));
  }
}

}  // namespace
}  // namespace frlq
