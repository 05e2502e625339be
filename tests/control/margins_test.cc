// Tests of the loop margins at the plant input (control/margins.h).
#include "control/margins.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/controller.h"
#include "linear/frequency_response.h"

namespace frlq {
namespace {

constexpr double kPi = std::numbers::pi;
// Crossings are interpolated linearly in log ω between grid points ~0.005 decades apart; the
// interpolation error of a smooth phase/magnitude is O(Δ²) ~ 1e-5 relative.
constexpr double kCrossingTolerance = 1e-3;
// A grid maximum of a smooth peak is low by O(Δ²) relative.
constexpr double kPeakTolerance = 1e-4;

Eigen::VectorXcd SampleLoop(const Eigen::VectorXd& omega,
                            const std::function<std::complex<double>(std::complex<double>)>& L) {
  Eigen::VectorXcd values(omega.size());
  for (Eigen::Index k = 0; k < omega.size(); ++k) values[k] = L({0.0, omega[k]});
  return values;
}

// Plant 1/(s(s+1)) with position and velocity outputs.
StateSpace MakeMotorPlant() {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(2, 2);
  A << 0, 1, 0, -1;
  B << 0, 1;
  C.setIdentity();
  StateSpace plant = MakeStateSpace(A, B, C);
  plant.input_names = {"command"};
  plant.output_names = {"carriage_position_m", "carriage_velocity_m_s"};
  return plant;
}

TEST(MarginsTest, IntegratorWithLagHasAnalyticPhaseMarginAndInfiniteGainMargin) {
  // L = k/(s(s+1)) through the full path (plant, P controller, loop broken at u).
  // |L(jω)| = 1 at ω_c² = (-1 + sqrt(1 + 4k²))/2; PM = 90° - atan(ω_c); phase never reaches
  // -180°, so the gain margin is infinite.
  const double k = 1.0;
  const LoopMargins margins = ComputeLoopMargins(MakeMotorPlant(), MakePdController({k, 0.0}));
  const double wc = std::sqrt((-1.0 + std::sqrt(1.0 + 4.0 * k * k)) / 2.0);
  EXPECT_EQ(margins.closed_loop_stability, LoopStability::kStable);
  EXPECT_NEAR(margins.gain_crossover_rad_s, wc, kCrossingTolerance * wc);
  EXPECT_NEAR(margins.phase_margin_deg, 90.0 - std::atan(wc) * 180.0 / kPi, 1e-2);
  EXPECT_TRUE(std::isinf(margins.gain_margin));
  EXPECT_NEAR(margins.delay_margin_s, margins.phase_margin_deg * kPi / 180.0 / wc, 1e-3);
  // max|S|: |S|² = x(x+1)/(x² - x + 1) with x = ω², maximal at x* = (1 + √3)/2.
  const double x = (1.0 + std::sqrt(3.0)) / 2.0;
  const double peak = std::sqrt(x * (x + 1.0) / (x * x - x + 1.0));
  EXPECT_NEAR(margins.peak_sensitivity, peak, kPeakTolerance * peak);
  EXPECT_NEAR(margins.peak_sensitivity_rad_s, std::sqrt(x), 0.02 * std::sqrt(x));
  EXPECT_NEAR(margins.sensitivity_disk_margin, 1.0 / peak, kPeakTolerance);
  EXPECT_NEAR(margins.sensitivity_disk_gain_low, 1.0 / (1.0 + 1.0 / peak), kPeakTolerance);
  EXPECT_NEAR(margins.sensitivity_disk_gain_high, 1.0 / (1.0 - 1.0 / peak), 1e-3);
}

TEST(MarginsTest, ThirdOrderLagHasAnalyticGainMargin) {
  // L = k/(s+1)³: phase -180° at ω = √3 where |L| = k/8, so GM = 8/k.
  const double k = 2.0;
  const Eigen::VectorXd omega = LogSpace(1e-2, 1e3, 3000);
  const LoopMargins margins = ComputeMarginsFromResponse(
      omega, SampleLoop(omega, [k](std::complex<double> s) { return k / std::pow(s + 1.0, 3); }),
      LoopStability::kStable);
  EXPECT_NEAR(margins.gain_margin, 8.0 / k, kCrossingTolerance * 8.0 / k);
  EXPECT_NEAR(margins.gain_margin_db, 20.0 * std::log10(8.0 / k), 1e-2);
  EXPECT_NEAR(margins.phase_crossover_rad_s, std::sqrt(3.0), kCrossingTolerance * std::sqrt(3.0));
  EXPECT_EQ(margins.lower_gain_margin, 0.0);
}

TEST(MarginsTest, FirstOrderLoopHasInfiniteGainMargin) {
  // L = 2/(s+1): |L| = 1 at ω = √3, PM = 180° - 60° = 120°, no phase crossover.
  const Eigen::VectorXd omega = LogSpace(1e-2, 1e5, 3000);
  const LoopMargins margins = ComputeMarginsFromResponse(
      omega, SampleLoop(omega, [](std::complex<double> s) { return 2.0 / (s + 1.0); }),
      LoopStability::kStable);
  EXPECT_TRUE(std::isinf(margins.gain_margin));
  EXPECT_TRUE(std::isnan(margins.phase_crossover_rad_s));
  EXPECT_NEAR(margins.phase_margin_deg, 120.0, 1e-2);
  EXPECT_NEAR(margins.gain_crossover_rad_s, std::sqrt(3.0), kCrossingTolerance * std::sqrt(3.0));
}

TEST(MarginsTest, IntegratorLoopHasSymmetricDiskMarginTwo) {
  // L = k/s: S - 1/2 = (s - k)/(2(s + k)) has modulus 1/2 at every frequency, so α = 2 exactly:
  // any gain in (0, ∞) and ±90° of phase (Seiler et al. 2020, the integrator example).
  const Eigen::VectorXd omega = LogSpace(1e-2, 1e5, 200);
  const LoopMargins margins = ComputeMarginsFromResponse(
      omega, SampleLoop(omega, [](std::complex<double> s) { return 5.0 / s; }),
      LoopStability::kStable);
  EXPECT_NEAR(margins.disk_margin, 2.0, 1e-12);
  // α = 2 up to rounding, so the gain range is (0, ∞) up to rounding too.
  EXPECT_LT(margins.disk_gain_low, 1e-12);
  EXPECT_GT(margins.disk_gain_high, 1e12);
  EXPECT_NEAR(margins.disk_phase_deg, 90.0, 1e-9);
  EXPECT_NEAR(margins.phase_margin_deg, 90.0, 1e-6);
}

TEST(MarginsTest, DiskMarginIsNoLargerThanClassicalMargins) {
  // Property: the disk's gain range lies inside [1/GM_lower, GM] and its phase below the PM
  // (the disk guarantees simultaneous variations, so it is conservative).
  const Eigen::VectorXd omega = LogSpace(1e-2, 1e3, 3000);
  const LoopMargins margins = ComputeMarginsFromResponse(
      omega, SampleLoop(omega, [](std::complex<double> s) { return 3.0 / std::pow(s + 1.0, 3); }),
      LoopStability::kStable);
  EXPECT_LE(margins.disk_gain_high, margins.gain_margin * (1.0 + 1e-6));
  EXPECT_LE(margins.disk_phase_deg, margins.phase_margin_deg + 1e-6);
}

TEST(MarginsTest, SampledLoopMarginsApproachContinuous) {
  const StateSpace plant = MakeMotorPlant();
  const StateSpace pd = MakePdController({4.0, 1.0});
  const LoopMargins continuous = ComputeLoopMargins(plant, pd);
  const LoopMargins sampled = ComputeLoopMargins(
      plant, DiscretizeController(pd, 5000.0, ControllerDiscretization::kZeroOrderHold));
  // The sample-and-hold adds a phase lag of about ω_c T/2 (0.01° here) plus the ZOH controller
  // approximation; 0.5° is generous.
  EXPECT_NEAR(sampled.phase_margin_deg, continuous.phase_margin_deg, 0.5);
  EXPECT_NEAR(sampled.gain_crossover_rad_s, continuous.gain_crossover_rad_s,
              1e-2 * continuous.gain_crossover_rad_s);
  // The hold only adds phase lag.
  EXPECT_LT(sampled.phase_margin_deg, continuous.phase_margin_deg);
}

TEST(MarginsTest, ControllerWithStatesMatchesDirectLoopEvaluation) {
  // A lag controller u = -(s + 2)/(s + 10)·10·y: L = 10 (s+2)/(s+10) / (s(s+1)) through the
  // modal evaluation of the controller must equal the analytic product.
  StateSpace controller =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -10.0), Eigen::RowVector3d(0.0, 1.0, 0.0),
                     Eigen::MatrixXd::Constant(1, 1, 80.0));
  // -10 (s+2)/(s+10) = -10 + 80/(s+10)  =>  xc' = -10 xc + y,  u = 80 xc - 10 y.
  controller.D = Eigen::RowVector3d(0.0, -10.0, 0.0);
  const Eigen::VectorXd omega = LogSpace(1e-1, 1e3, 50);
  const Eigen::VectorXcd L = LoopGainAtPlantInput(MakeMotorPlant(), controller, {}, omega);
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const std::complex<double> s(0.0, omega[k]);
    const std::complex<double> expected = 10.0 * (s + 2.0) / (s + 10.0) / (s * (s + 1.0));
    EXPECT_NEAR(std::abs(L[k] - expected), 0.0, 1e-10 * std::abs(expected));
  }
}

}  // namespace
}  // namespace frlq
