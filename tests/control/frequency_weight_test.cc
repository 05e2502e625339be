// Tests of the FRLQ frequency weights: analytic values of eq. (5) and of the second-order
// sections, realization = transfer function, minimality, and validation messages.
#include "control/frequency_weight.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "core/input_error.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// Evaluations are a handful of floating-point operations on O(1)..O(1e4) numbers; 1e-12
// relative is ~1e4 ulp, far above rounding and far below any modelling error.
constexpr double kEvaluationTolerance = 1e-12;
// Realization vs. closed-form transfer function: one complex linear solve of size <= 8 with
// condition number up to ~1e4 (frequencies up to 1e3 rad/s), so 1e-10 relative.
constexpr double kRealizationTolerance = 1e-10;

std::complex<double> RealizationResponse(const StateSpace& system, double omega_rad_s) {
  const Eigen::Index n = system.num_states();
  const std::complex<double> s(0.0, omega_rad_s);
  if (n == 0) return system.D(0, 0);
  const Eigen::MatrixXcd M =
      s * Eigen::MatrixXcd::Identity(n, n) - system.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(system.B.col(0).cast<std::complex<double>>());
  return (system.C.row(0).cast<std::complex<double>>() * x)(0) + system.D(0, 0);
}

InputWeight ThreeSectionWeight() {
  InputWeight weight;
  weight.r = 0.7;
  weight.sections = {FirstOrderWeightSection{0.02, 0.2}, MakePeakSection(36.0, 5.0, 0.05),
                     MakeNotchSection(300.0, 0.2, 0.5)};
  return weight;
}

TEST(FirstOrderWeight, MatchesEquation5) {
  const InputWeight weight = MakePaperWeights(0.02, 0.2, 1.5).input;
  for (const double w : {0.0, 1.0, 5.0, 50.0, 1000.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> expected = 1.5 * (0.2 * s + 1.0) / (0.02 * s + 1.0);
    EXPECT_NEAR(std::abs(weight.Evaluate(w) - expected), 0.0, kEvaluationTolerance * 100.0);
  }
  EXPECT_DOUBLE_EQ(weight.DcGain(), 1.5);
  EXPECT_DOUBLE_EQ(weight.HighFrequencyGain(), 1.5 * 10.0);
}

TEST(FirstOrderWeight, HighFrequencyInputCostsBetaOverAlphaSquaredMore) {
  const double alpha = 0.02, beta = 0.2;
  const InputWeight weight = MakePaperWeights(alpha, beta, 1.0).input;
  // Far below 1/beta and far above 1/alpha the weight is flat; the cost ratio |W|^2 tends to
  // (beta/alpha)^2 = 100. At w = 1e-4 and 1e7 rad/s the relative deviation is ~1e-5.
  const double low = std::norm(weight.Evaluate(1e-4));
  const double high = std::norm(weight.Evaluate(1e7));
  constexpr double kAsymptoteTolerance = 1e-4;
  EXPECT_NEAR(high / low, (beta / alpha) * (beta / alpha), 100.0 * kAsymptoteTolerance);
  // Monotone increase in between (a lead-type weight: no peak).
  double previous = 0.0;
  for (double w = 0.01; w < 1e5; w *= 1.5) {
    const double value = std::abs(weight.Evaluate(w));
    EXPECT_GT(value, previous) << "at " << w << " rad/s";
    previous = value;
  }
}

TEST(SecondOrderWeight, PeakIsMaximalAtChosenFrequency) {
  const SecondOrderWeightSection peak = MakePeakSection(36.0, 8.0, 0.05);
  EXPECT_DOUBLE_EQ(peak.numerator_damping, 0.4);
  const double at_centre = std::abs(EvaluateSection(peak, 36.0));
  EXPECT_NEAR(at_centre, 8.0, 8.0 * kEvaluationTolerance);
  double best_w = 0.0, best = 0.0;
  for (double w = 0.1; w < 1e4; w *= 1.001) {
    const double value = std::abs(EvaluateSection(peak, w));
    EXPECT_LE(value, at_centre * (1.0 + kEvaluationTolerance)) << "at " << w << " rad/s";
    if (value > best) best = value, best_w = w;
  }
  // Grid spacing 0.1 % in frequency.
  EXPECT_NEAR(best_w, 36.0, 36.0 * 1e-3);
  // Unity gain far from the peak on both sides.
  EXPECT_NEAR(std::abs(EvaluateSection(peak, 1e-3)), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(EvaluateSection(peak, 1e6)), 1.0, 1e-6);
}

TEST(SecondOrderWeight, NotchIsMinimalAtChosenFrequency) {
  const SecondOrderWeightSection notch = MakeNotchSection(120.0, 0.1, 0.7);
  const double at_centre = std::abs(EvaluateSection(notch, 120.0));
  EXPECT_NEAR(at_centre, 0.1, kEvaluationTolerance);
  for (double w = 0.1; w < 1e5; w *= 1.01) {
    EXPECT_GE(std::abs(EvaluateSection(notch, w)), at_centre * (1.0 - kEvaluationTolerance));
  }
}

TEST(InputWeight, RealizationMatchesCascadeTransferFunction) {
  const InputWeight weight = ThreeSectionWeight();
  ASSERT_TRUE(weight.IsValid(nullptr));
  const StateSpace realization = weight.Realization();
  EXPECT_EQ(realization.num_states(), 5);
  EXPECT_EQ(weight.order(), 5);
  EXPECT_EQ(realization.state_names.size(), 5u);
  for (const double w : {0.0, 0.3, 3.0, 36.0, 100.0, 300.0, 1000.0}) {
    const std::complex<double> expected = weight.Evaluate(w);
    EXPECT_NEAR(std::abs(RealizationResponse(realization, w) - expected), 0.0,
                kRealizationTolerance * std::abs(expected))
        << "at " << w << " rad/s";
  }
  EXPECT_NEAR(realization.D(0, 0), weight.HighFrequencyGain(), kEvaluationTolerance);
}

TEST(InputWeight, RealizationIsMinimalStableAndMinimumPhase) {
  const StateSpace w = ThreeSectionWeight().Realization();
  const Eigen::Index n = w.num_states();
  Eigen::MatrixXd controllability(n, n), observability(n, n);
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(n, n);
  // Scale A to unit norm so the Krylov matrices are not dominated by the fastest section.
  const double scale = w.A.norm();
  const Eigen::MatrixXd As = w.A / scale;
  for (Eigen::Index k = 0; k < n; ++k) {
    controllability.col(k) = power * w.B;
    observability.row(k) = w.C * power;
    power = As * power;
  }
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(controllability).rank(), n);
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(observability).rank(), n);
  const Eigen::VectorXcd poles = w.A.eigenvalues();
  const Eigen::MatrixXd zero_dynamics = w.A - w.B * w.C / w.D(0, 0);
  const Eigen::VectorXcd zeros = zero_dynamics.eigenvalues();
  for (Eigen::Index i = 0; i < n; ++i) {
    EXPECT_LT(poles(i).real(), 0.0);
    EXPECT_LT(zeros(i).real(), 0.0);
  }
}

TEST(InputWeight, NoSectionsIsConstantGain) {
  InputWeight weight;
  weight.r = 2.5;
  weight.sections.clear();
  const StateSpace realization = weight.Realization();
  EXPECT_EQ(realization.num_states(), 0);
  EXPECT_DOUBLE_EQ(realization.D(0, 0), 2.5);
  EXPECT_DOUBLE_EQ(std::abs(weight.Evaluate(123.0)), 2.5);
}

TEST(WeightValidation, BetaNotAboveAlphaIsRejectedWithMessage) {
  FrlqWeights weights = MakePaperWeights(0.2, 0.2, 1.0);
  std::string error;
  EXPECT_FALSE(weights.IsValid(&error));
  EXPECT_NE(error.find("input.sections[0].beta_s = 0.2"), std::string::npos) << error;
  EXPECT_NE(error.find("> alpha_s = 0.2"), std::string::npos) << error;
  weights = MakePaperWeights(0.2, 0.02, 1.0);
  EXPECT_FALSE(weights.IsValid(&error));
  EXPECT_NE(error.find("beta_s = 0.02"), std::string::npos) << error;
  weights = MakePaperWeights(-0.01, 0.02, 1.0);
  EXPECT_FALSE(weights.IsValid(&error));
  EXPECT_NE(error.find("alpha_s = -0.01"), std::string::npos) << error;
}

TEST(WeightValidation, NonPositiveRIsRejectedWithMessage) {
  for (const double r : {0.0, -1.0, std::nan("")}) {
    const FrlqWeights weights = MakePaperWeights(0.02, 0.2, r);
    std::string error;
    EXPECT_FALSE(weights.IsValid(&error));
    EXPECT_NE(error.find("input.r = "), std::string::npos) << error;
    EXPECT_NE(error.find("> 0"), std::string::npos) << error;
  }
}

TEST(WeightValidation, NonMinimumPhaseSectionIsRejectedWithMessage) {
  InputWeight weight = ThreeSectionWeight();
  weight.sections[1] = SecondOrderWeightSection{36.0, -0.2, 0.05};
  std::string error;
  EXPECT_FALSE(weight.IsValid(&error));
  EXPECT_NE(error.find("input.sections[1].numerator_damping = -0.2"), std::string::npos) << error;
  EXPECT_NE(error.find("minimum phase"), std::string::npos) << error;
  EXPECT_THROW(weight.Realization(), ContractError);

  weight.sections[1] = SecondOrderWeightSection{36.0, 0.2, 0.0};
  EXPECT_FALSE(weight.IsValid(&error));
  EXPECT_NE(error.find("denominator_damping = 0"), std::string::npos) << error;
  weight.sections[1] = SecondOrderWeightSection{-36.0, 0.2, 0.1};
  EXPECT_FALSE(weight.IsValid(&error));
  EXPECT_NE(error.find("frequency_rad_s = -36"), std::string::npos) << error;
  weight.sections[1] = SecondOrderWeightSection{36.0, 0.3, 0.3};
  EXPECT_FALSE(weight.IsValid(&error));
  EXPECT_NE(error.find("must differ"), std::string::npos) << error;
}

TEST(WeightValidation, OutputWeightMessages) {
  FrlqWeights weights = MakePaperWeights();
  EXPECT_TRUE(weights.IsValid(nullptr));
  weights.output.q = 0.0;
  std::string error;
  EXPECT_FALSE(weights.IsValid(&error));
  EXPECT_NE(error.find("output.q = 0"), std::string::npos) << error;
  weights.output.q = 10.0;
  weights.output.integral_weight = -1.0;
  EXPECT_FALSE(weights.IsValid(&error));
  EXPECT_NE(error.find("output.integral_weight = -1"), std::string::npos) << error;
  weights.output.integral_weight = 5.0;
  EXPECT_TRUE(weights.IsValid(&error));
  EXPECT_TRUE(weights.output.has_integral_action());
}

}  // namespace
}  // namespace frlq
