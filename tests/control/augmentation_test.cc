// Tests of the FRLQ augmentation: the cost identity e² + q y² + q_i ξ² = xa'Q xa + 2 xa'N u +
// u'R u, the structure of the augmented plant, and (the required test) that the general form
// gives the same controller as the paper's eq. (7) with the filter inverted.
#include "control/augmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "control/frlq_synthesis.h"
#include "control/riccati.h"
#include "core/input_error.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// Quadratic forms of O(1e3) entries evaluated two ways: 1e-10 relative is ~1e6 ulp.
constexpr double kIdentityTolerance = 1e-10;
// Two independent Riccati solves (relative residual <= 1e-10 each, condition ~1e3 for the
// paper's design), compared after an exact change of variables: 1e-7 relative.
constexpr double kEquivalenceTolerance = 1e-7;

StateSpace RoundedModel() { return MakePaperDesignModel(PaperDesignModel::kRounded); }

Eigen::VectorXcd SortedPoles(const Eigen::MatrixXd& A) {
  Eigen::VectorXcd poles = A.eigenvalues();
  std::sort(poles.data(), poles.data() + poles.size(), [](auto a, auto b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return poles;
}

TEST(Augmentation, ShapesOffsetsAndNames) {
  FrlqWeights weights = MakePaperWeights();
  weights.input.sections.push_back(MakePeakSection(36.0, 4.0, 0.1));
  weights.output.integral_weight = 50.0;
  const AugmentedPlant aug = AugmentPlant(RoundedModel(), weights);
  EXPECT_EQ(aug.num_states(), 2 + 3 + 1);
  EXPECT_EQ(aug.weight_state_offset, 2);
  EXPECT_EQ(aug.num_weight_states, 3);
  EXPECT_EQ(aug.integrator_state_offset, 5);
  EXPECT_EQ(aug.num_integrator_states, 1);
  std::string error;
  EXPECT_TRUE(aug.system.IsValid(&error)) << error;
  EXPECT_EQ(aug.system.state_names[0], "position_m");
  EXPECT_EQ(aug.system.state_names[5], "integral_of_position_m_s");
  EXPECT_EQ(aug.Q.rows(), 6);
  EXPECT_EQ(aug.N.rows(), 6);
  EXPECT_NEAR(aug.R(0, 0), 100.0, 1e-12);  // (r β/α)² = 10²
  EXPECT_TRUE((aug.Q - aug.Q.transpose()).norm() == 0.0);
  EXPECT_GE(aug.Q.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff(), -1e-9);
  // The integrator integrates the position output.
  EXPECT_DOUBLE_EQ(aug.system.A(5, 0), 1.0);
  EXPECT_DOUBLE_EQ(aug.Q(5, 5), 50.0);
}

TEST(Augmentation, CostIdentityHoldsForRandomStatesAndInputs) {
  FrlqWeights weights = MakePaperWeights(0.01, 0.3, 2.0, 400.0);
  weights.input.sections.push_back(MakeNotchSection(80.0, 0.3, 0.4));
  weights.output.integral_weight = 7.0;
  const AugmentedPlant aug = AugmentPlant(RoundedModel(), weights);
  std::mt19937 rng(12345);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd xa(aug.num_states());
    for (Eigen::Index i = 0; i < xa.size(); ++i) xa(i) = normal(rng);
    const double u = normal(rng);
    const double y = (aug.system.C.row(0) * xa)(0);
    const double e = (aug.system.C.row(1) * xa)(0) + aug.system.D(1, 0) * u;
    const double xi = xa(aug.integrator_state_offset);
    const double direct = e * e + weights.output.q * y * y + 7.0 * xi * xi;
    const double quadratic = (xa.transpose() * aug.Q * xa)(0) +
                             2.0 * (xa.transpose() * aug.N)(0) * u + aug.R(0, 0) * u * u;
    EXPECT_NEAR(direct, quadratic, kIdentityTolerance * std::max(1.0, std::abs(direct)));
  }
}

TEST(Augmentation, RejectsMimoDesignModelAndInvalidWeights) {
  StateSpace mimo = RoundedModel();
  mimo.C = Eigen::MatrixXd::Identity(2, 2);
  mimo.D = Eigen::MatrixXd::Zero(2, 1);
  mimo.output_names = {"position_m", "velocity_m_s"};
  EXPECT_THROW(AugmentPlant(mimo, MakePaperWeights()), ContractError);
  EXPECT_THROW(AugmentPlant(RoundedModel(), MakePaperWeights(0.2, 0.1)), ContractError);
}

// The printed eq. (6), corrected, realizes eq. (5) with the same z as eq. (7):
//   z' = -z/α + (rβ/α) u,  e = (1/β - 1/α) z + (rβ/α) u.
// The printed output coefficient (1/α - 1/β) has the wrong sign: it would give W(0) =
// r(2β - α)/α instead of r.
TEST(PaperEquation6, CorrectedFormRealizesEquation5AndPrintedSignDoesNot) {
  const double alpha = 0.02, beta = 0.2, r = 1.3;
  const double a = -1.0 / alpha, b = r * beta / alpha, d = r * beta / alpha;
  const double c_corrected = 1.0 / beta - 1.0 / alpha;
  const double c_printed = 1.0 / alpha - 1.0 / beta;
  const InputWeight weight = MakePaperWeights(alpha, beta, r).input;
  for (const double w : {0.0, 1.0, 10.0, 100.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> corrected = c_corrected * b / (s - a) + d;
    const std::complex<double> printed = c_printed * b / (s - a) + d;
    EXPECT_NEAR(std::abs(corrected - weight.Evaluate(w)), 0.0, 1e-12 * std::abs(corrected));
    EXPECT_GT(std::abs(printed - weight.Evaluate(w)), 0.1);
  }
  EXPECT_NEAR(std::abs(c_printed * b / (-a) + d), r * (2.0 * beta - alpha) / alpha, 1e-9);
}

// Eq. (7)'s printed A_e, B_e: the inverse filter z' = -z/β + e, u = c z + d e composed with W
// must be the identity, i.e. (c/(s + 1/β) + d) W(s) = 1.
TEST(PaperEquation7, PrintedInverseFilterInvertsEquation5) {
  const double alpha = 0.02, beta = 0.2, r = 1.3;
  const double c = (1.0 / r) * (1.0 / beta - alpha / (beta * beta));
  const double d = alpha / (r * beta);
  const InputWeight weight = MakePaperWeights(alpha, beta, r).input;
  for (const double w : {0.0, 0.5, 5.0, 50.0, 500.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> inverse = c / (s + 1.0 / beta) + d;
    EXPECT_NEAR(std::abs(inverse * weight.Evaluate(w) - 1.0), 0.0, 1e-12);
  }
}

// Required test: the general form (forward weight, cross term) and the paper's eq. (7)
// (inverted filter, input e) give the same control law u(x, z) and the same closed loop.
void ExpectGeneralFormEqualsEquation7(const StateSpace& model, const FrlqWeights& weights) {
  const AugmentedPlant aug = AugmentPlant(model, weights);
  const RiccatiSolution general =
      SolveContinuousRiccati(aug.system.A, aug.system.B, aug.Q, aug.R, aug.N);
  const PaperGains paper = SolvePaperEquation7(model, weights);
  // General form: u = -Kx x - Kzw z_w, with the paper's z = z_scale z_w.
  const double Ux = general.K(0, 0), Uv = general.K(0, 1), Uz = general.K(0, 2) / paper.z_scale;
  const double scale = std::max({std::abs(Ux), std::abs(Uv), std::abs(Uz)});
  EXPECT_NEAR(Ux, paper.Ux, kEquivalenceTolerance * scale);
  EXPECT_NEAR(Uv, paper.Uv, kEquivalenceTolerance * scale);
  EXPECT_NEAR(Uz, paper.Uz, kEquivalenceTolerance * scale);

  // Closed-loop poles: general form A_a - B_a K vs. eq. (7) A_e - B_e K_e.
  const double beta = std::get<FirstOrderWeightSection>(weights.input.sections[0]).beta_s;
  Eigen::MatrixXd Ae = Eigen::MatrixXd::Zero(3, 3);
  Ae(0, 0) = -1.0 / beta;
  Ae.block(1, 0, 2, 1) = model.B * paper.c;
  Ae.bottomRightCorner(2, 2) = model.A;
  Eigen::MatrixXd Be(3, 1);
  Be << 1.0, model.B * paper.d;
  Eigen::RowVector3d Ke(paper.Kz, paper.Kx, paper.Kv);
  const Eigen::VectorXcd paper_poles = SortedPoles(Ae - Be * Ke);
  const Eigen::VectorXcd general_poles = SortedPoles(aug.system.A - aug.system.B * general.K);
  ASSERT_EQ(paper_poles.size(), general_poles.size());
  for (Eigen::Index i = 0; i < paper_poles.size(); ++i) {
    EXPECT_NEAR(std::abs(paper_poles(i) - general_poles(i)), 0.0,
                kEquivalenceTolerance * std::abs(paper_poles(i)))
        << paper_poles(i) << " vs " << general_poles(i);
  }

  // The optimal costs agree too: x0' X x0 for the same physical initial state (z = z_w = 0).
  const Eigen::Vector2d x0(1.0, -0.5);
  Eigen::Vector3d xa0(x0(0), x0(1), 0.0);
  const RiccatiSolution eq7 = SolveContinuousRiccati(
      Ae, Be,
      [&] {
        Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(3, 3);
        Q.bottomRightCorner(2, 2) = weights.output.q * model.C.transpose() * model.C;
        return Q;
      }(),
      Eigen::MatrixXd::Identity(1, 1));
  Eigen::Vector3d xe0(0.0, x0(0), x0(1));
  const double cost_general = xa0.dot(general.X * xa0);
  const double cost_eq7 = xe0.dot(eq7.X * xe0);
  EXPECT_NEAR(cost_general, cost_eq7, kEquivalenceTolerance * cost_eq7);
}

TEST(PaperEquation7, GeneralFormGivesSameControllerForTable2Design) {
  ExpectGeneralFormEqualsEquation7(MakePaperDesignModel(PaperDesignModel::kRounded),
                                   MakePaperWeights());
  ExpectGeneralFormEqualsEquation7(MakePaperDesignModel(PaperDesignModel::kMeasured),
                                   MakePaperWeights());
}

TEST(PaperEquation7, GeneralFormGivesSameControllerForOtherFirstOrderWeights) {
  ExpectGeneralFormEqualsEquation7(RoundedModel(), MakePaperWeights(0.005, 0.05, 0.5, 100.0));
  ExpectGeneralFormEqualsEquation7(RoundedModel(), MakePaperWeights(0.05, 2.0, 3.0, 1e4));
}

}  // namespace
}  // namespace frlq
