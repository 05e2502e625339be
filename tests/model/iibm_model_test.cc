// The IIBM axis-1 truth model (problems/iibm_axis1/model.yaml) against the paper's printed
// eq. (2) rows (Lee & Rutherford 1999, Section 3), hand calculations from Table 1, and physics
// checks (symmetry, energy decay, rigid-body integrator, mode locations).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>
#include <numbers>

#include "linear/discretization.h"
#include "model/mechanical_network.h"
#include "model/modes.h"
#include "testing/iibm.h"

namespace frlq {
namespace {

// Table 1 values, typed again here (independently of model.yaml) so that the comparison with
// the printed matrix is a real oracle.
constexpr double kJm = 0.00396, kBm = 7.12e-3, kRa = 1.765, kLa = 14.6e-3, kGR = 3.1;
constexpr double kKe = 0.467, kKt = 0.468, kR = 0.0508, kJp = 1.46e-4, kBp = 0.01472;
constexpr double kM = 14.97, kBf = 76.099, kM1 = 62.79, kM2 = 51.18, kM3 = 62.79;
constexpr double kBb = 3.12e-4, kKb = 2.05e4;
constexpr double kEA = 1.544e7 * 0.6858;
constexpr double kJeq = kJm + kJp / (kGR * kGR);
constexpr double kBeq = kBm + kBp / (kGR * kGR);
// Belt at centre of stroke by geometry: K1 = p1-carriage, K2 = carriage-p2 (0.6858 m each),
// K3 = return run (1.3716 m), in the printed matrix's labelling.
constexpr double kK1 = kEA / 0.6858, kK2 = kEA / 0.6858, kK3 = kEA / 1.3716;

// Relative tolerance for entries that are the same formula evaluated in a different order
// (a few ulps of double; entries span 1e-6..1e10, so relative not absolute).
constexpr double kFormulaRelTol = 1e-12;

// State indices of eq. (2): [i_a, theta_m, omega_m, theta_p2, omega_p2, x, v, x3, v3, x1, v1,
// x2, v2].
enum State { kI = 0, kThM, kWm, kThP2, kWp2, kX, kV, kX3, kV3, kX1, kV1, kX2, kV2 };

class IibmModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    network_ = MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
    system_ = network_.AssembleStateSpace();
  }
  void ExpectEntry(int row, int col, double expected) const {
    const double actual = system_.A(row, col);
    EXPECT_NEAR(actual, expected, kFormulaRelTol * std::abs(expected) + 1e-300)
        << "A(" << row + 1 << "," << col + 1 << ") [" << system_.state_names[row] << " <- "
        << system_.state_names[col] << "]";
  }
  MechanicalNetwork network_;
  StateSpace system_;
};

TEST_F(IibmModelTest, StateOrderAndNamesFollowEquation2) {
  ASSERT_EQ(system_.num_states(), 13);
  ASSERT_EQ(system_.num_inputs(), 1);
  const std::vector<std::string> expected = {
      "armature_current_a", "motor_angle_rad",     "motor_rate_rad_s",      "pulley2_angle_rad",
      "pulley2_rate_rad_s", "carriage_position_m", "carriage_velocity_m_s", "beam3_position_m",
      "beam3_velocity_m_s", "beam1_position_m",    "beam1_velocity_m_s",    "beam2_position_m",
      "beam2_velocity_m_s"};
  EXPECT_EQ(system_.state_names, expected);
  EXPECT_EQ(system_.input_names, std::vector<std::string>{"command"});
  EXPECT_EQ(system_.output_names.front(), "carriage_position_m");
}

TEST_F(IibmModelTest, ElectricalAndKinematicRowsMatchPrintedRows) {
  // Row 1: di/dt = -Ra/La i - Ke/La omega_m + u/La (B has 1/La in the current row only).
  ExpectEntry(kI, kI, -kRa / kLa);
  ExpectEntry(kI, kWm, -kKe / kLa);
  for (int c = 0; c < 13; ++c) {
    if (c != kI && c != kWm) {
      EXPECT_EQ(system_.A(kI, c), 0.0) << "A(1," << c + 1 << ")";
    }
  }
  EXPECT_NEAR(system_.B(kI, 0), 1.0 / kLa, kFormulaRelTol / kLa);
  for (int r = 1; r < 13; ++r) EXPECT_EQ(system_.B(r, 0), 0.0) << "B(" << r + 1 << ")";
  // Rows 2, 4, 6, 8, 10, 12: position' = velocity.
  for (int r : {kThM, kThP2, kX, kX3, kX1, kX2}) {
    for (int c = 0; c < 13; ++c) EXPECT_EQ(system_.A(r, c), c == r + 1 ? 1.0 : 0.0);
  }
}

TEST_F(IibmModelTest, MotorRowMatchesPrintedRow3) {
  ExpectEntry(kWm, kI, kKt / kJeq);
  ExpectEntry(kWm, kThM, -(kR * kR / (kGR * kGR)) * (kK1 + kK3) / kJeq);  // -K_eq/J_eq
  ExpectEntry(kWm, kWm, -kBeq / kJeq);
  ExpectEntry(kWm, kThP2, kK3 * kR * kR / (kGR * kJeq));
  ExpectEntry(kWm, kX, kK1 * kR / (kGR * kJeq));
  for (int c : {kWp2, kV, kX3, kV3, kX1, kV1, kX2, kV2}) EXPECT_EQ(system_.A(kWm, c), 0.0);
}

TEST_F(IibmModelTest, Pulley2RowIsPrintedRow5WithJp2Throughout) {
  // The printed row mixes J_p1 and J_p2; every entry divides by the idler's own inertia J_p.
  ExpectEntry(kWp2, kThM, kK3 * kR * kR / (kGR * kJp));
  ExpectEntry(kWp2, kThP2, -(kK2 + kK3) * kR * kR / kJp);
  ExpectEntry(kWp2, kWp2, -kBp / kJp);
  ExpectEntry(kWp2, kX, kK2 * kR / kJp);
  for (int c : {kI, kWm, kV, kX3, kV3, kX1, kV1, kX2, kV2}) EXPECT_EQ(system_.A(kWp2, c), 0.0);
}

TEST_F(IibmModelTest, CarriageRowIsPrintedRow7WithMinusK1PlusK2AndBearingCoupling) {
  ExpectEntry(kV, kThM, kK1 * kR / (kGR * kM));
  ExpectEntry(kV, kThP2, kK2 * kR / kM);
  ExpectEntry(kV, kX, -(kK1 + kK2) / kM);  // printed "-K1 + K2": a typo
  ExpectEntry(kV, kV, -kBf / kM);
  ExpectEntry(kV, kV3, kBf / kM);  // A12: the coupling the paper does not print
  for (int c : {kI, kWm, kWp2, kX3, kX1, kV1, kX2, kV2}) EXPECT_EQ(system_.A(kV, c), 0.0);
}

TEST_F(IibmModelTest, StructureRowsMatchPrintedA22PlusBearingAndGrounding) {
  // Beam M3: printed row 2 of A22, plus the bearing coupling b_f (A21).
  ExpectEntry(kV3, kX3, -2 * kKb / kM3);
  ExpectEntry(kV3, kV3, -(2 * kBb + kBf) / kM3);
  ExpectEntry(kV3, kX1, kKb / kM3);
  ExpectEntry(kV3, kV1, kBb / kM3);
  ExpectEntry(kV3, kX2, kKb / kM3);
  ExpectEntry(kV3, kV2, kBb / kM3);
  ExpectEntry(kV3, kV, kBf / kM3);
  // Beams M1, M2: printed rows, plus the grounding k_ground = K_b, b_ground = b_b (our choice).
  ExpectEntry(kV1, kX3, kKb / kM1);
  ExpectEntry(kV1, kV3, kBb / kM1);
  ExpectEntry(kV1, kX1, -kKb / kM1 - kKb / kM1);
  ExpectEntry(kV1, kV1, -kBb / kM1 - kBb / kM1);
  ExpectEntry(kV2, kX3, kKb / kM2);
  ExpectEntry(kV2, kV3, kBb / kM2);
  ExpectEntry(kV2, kX2, -kKb / kM2 - kKb / kM2);
  ExpectEntry(kV2, kV2, -kBb / kM2 - kBb / kM2);
  EXPECT_EQ(system_.A(kV1, kX2), 0.0);
  EXPECT_EQ(system_.A(kV2, kX1), 0.0);
}

TEST_F(IibmModelTest, MassDampingStiffnessAreSymmetricAndSemidefinite) {
  const SecondOrderModel<double> model =
      network_.AssembleSecondOrder<double>(network_.nominal_parameters());
  for (const Eigen::MatrixXd* matrix : {&model.M, &model.C, &model.K}) {
    EXPECT_EQ((*matrix - matrix->transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::VectorXd eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(*matrix).eigenvalues();
    // Semidefinite up to round-off relative to the largest eigenvalue.
    EXPECT_GE(eigenvalues.minCoeff(), -1e-12 * eigenvalues.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(model.M).eigenvalues().minCoeff(), 0.0);
}

// Energy E = 1/2 q'Mq' + 1/2 q'Kq + 1/2 L i^2 = 1/2 x' P x. With zero input, dE/dt = x' P A x =
// 1/2 x'(PA + A'P)x must be <= 0: the motor's gyrator coupling (Kt i omega vs Ke i omega) is
// lossless only when Kt = Ke in SI; Table 1 has Kt = 0.468 and Ke = 0.467, so we also simulate.
TEST_F(IibmModelTest, EnergyDecaysWithZeroInputFromRandomInitialStates) {
  const SecondOrderModel<double> model =
      network_.AssembleSecondOrder<double>(network_.nominal_parameters());
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(13, 13);
  P(0, 0) = model.inductance_h;
  for (int k = 0; k < 6; ++k) {
    for (int j = 0; j < 6; ++j) {
      P(1 + 2 * k, 1 + 2 * j) = model.K(k, j);
      P(2 + 2 * k, 2 + 2 * j) = model.M(k, j);
    }
  }
  auto energy = [&P](const Eigen::VectorXd& x) { return 0.5 * x.dot(P * x); };
  // Symmetric part of A in the energy metric: negative semidefinite (up to round-off relative
  // to its largest eigenvalue, whose size is set by R_a and the belt damping).
  const Eigen::MatrixXd dissipation = P * system_.A + system_.A.transpose() * P;
  const Eigen::VectorXd rates =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (dissipation + dissipation.transpose()))
          .eigenvalues();
  EXPECT_LE(rates.maxCoeff(), 1e-9 * rates.cwiseAbs().maxCoeff());
  // Exact propagation (expm) over 1 ms steps; expm is exact for any step length, so the step
  // need not resolve the 0.3 ms belt period.
  const double step_s = 1e-3;
  const Eigen::MatrixXd Phi = MatrixExponential(system_.A * step_s);
  std::srand(7);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd x = Eigen::VectorXd::Random(13);
    double previous = energy(x);
    const double initial = previous;
    for (int k = 0; k < 2000; ++k) {
      x = Phi * x;
      const double now = energy(x);
      // Allow the relative round-off of one expm product (~1e-12) but no growth beyond it.
      EXPECT_LE(now, previous * (1.0 + 1e-9) + 1e-15) << "trial " << trial << " step " << k;
      previous = now;
    }
    EXPECT_LT(previous, initial);
  }
}

TEST_F(IibmModelTest, OneRigidBodyIntegratorAndHandComputedVelocityConstant) {
  const LowFrequencyGain gain =
      ComputeLowFrequencyGain(system_, system_.OutputIndex("carriage_position_m"));
  ASSERT_EQ(gain.status, LowFrequencyGainStatus::kOk) << gain.message;
  EXPECT_EQ(gain.num_zero_poles, 1);
  // Hand calculation: at constant speed the structure is static (grounded), so the motor sees
  // the damping b_tot = b_eq + b_p/GR^2 (idler) + b_f R^2/GR^2 (bearing), and
  // omega_m = Kt u / (Ra b_tot + Kt Ke), v = R/GR omega_m.
  const double b_total = kBeq + kBp / (kGR * kGR) + kBf * kR * kR / (kGR * kGR);
  const double expected = kKt / (kRa * b_total + kKt * kKe) * kR / kGR;  // 0.028134 m/s/V
  // The formula is exact; the numerical null-space route loses a few digits to the 1e14 spread
  // of A's entries, hence 1e-8 relative.
  EXPECT_NEAR(gain.velocity_constant, expected, 1e-8 * expected);
  EXPECT_NEAR(expected, 0.028134, 5e-6);
  // Eq. (1): 9.1095/25.133 = 0.36245 m/s/V, about 12.9 times the Table 1 model's.
  EXPECT_NEAR(0.36245 / gain.velocity_constant, 12.88, 0.05);
  // The motor encoder (R/GR theta_m) sees the same steady speed as the carriage.
  const LowFrequencyGain motor =
      ComputeLowFrequencyGain(system_, system_.OutputIndex("motor_position_m"));
  EXPECT_NEAR(motor.velocity_constant, expected, 1e-8 * expected);
  std::cout << "[ info ] " << gain.message << "\n";
}

TEST_F(IibmModelTest, ModesStructureNear6HzAndBeltAbove1000RadS) {
  const SecondOrderModel<double> model =
      network_.AssembleSecondOrder<double>(network_.nominal_parameters());
  std::vector<std::string> groups;
  for (const auto& c : network_.coordinates()) groups.push_back(c.group);
  const ModeAnalysis analysis = AnalyzeModes(model, groups);
  std::cout << analysis.FullReport();
  int rigid = 0, structure_near_6hz = 0, belt = 0, real = 0;
  for (const Mode& mode : analysis.modes) {
    if (mode.kind == ModeKind::kRigidBody) ++rigid;
    if (mode.kind == ModeKind::kRealPole) ++real;
    if (mode.kind != ModeKind::kOscillatory) continue;
    EXPECT_LT(mode.damping_ratio, 0.05) << mode.name;  // all lightly damped
    if (mode.frequency_rad_s > 30.0 && mode.frequency_rad_s < 40.0) {
      ++structure_near_6hz;
      EXPECT_EQ(mode.name.rfind("structure:", 0), 0u) << mode.name;
      // Dominated by the beams: the drive coordinates carry < 10 % of its kinetic energy.
      double drive = 0.0;
      for (const auto& [name, share] : mode.energy_shares) {
        if (name == "motor" || name == "pulley2" || name == "carriage") drive += share;
      }
      EXPECT_LT(drive, 0.1) << mode.name;
    }
    if (mode.frequency_rad_s > 1000.0) {
      ++belt;
      EXPECT_EQ(mode.name.rfind("drive:", 0), 0u) << mode.name;
    }
  }
  EXPECT_EQ(rigid, 1);
  EXPECT_EQ(structure_near_6hz, 1);
  EXPECT_EQ(belt, 2);
  EXPECT_EQ(real, 2);
}

// Reference values: numpy.linalg.eigvals (numpy 1.24, LAPACK dgeev with balancing) of the same
// 13x13 A built independently in Python from Table 1 (script and output in
// tests/data/model/README.md). The values were printed to 5 significant digits; see the
// tolerance below. Any larger difference means a modelling change.
TEST_F(IibmModelTest, PolesMatchIndependentPythonReference) {
  struct Reference {
    double real, imag;
  };
  const std::vector<Reference> reference = {{-0.2915, 14.123},  {-22.986, 0.0}, {-0.012717, 26.795},
                                            {-0.25953, 34.458}, {-101.73, 0.0}, {-1.8602, 1663.5},
                                            {-50.31, 20254.0}};
  const Eigen::VectorXcd poles = EigenDecomposeBalanced(system_.A).eigenvalues;
  for (const Reference& r : reference) {
    double best = 1e300;
    for (Eigen::Index k = 0; k < poles.size(); ++k) {
      best = std::min(best, std::abs(poles[k] - std::complex<double>(r.real, r.imag)));
    }
    // 5 significant digits were printed: 1e-4 relative on |pole| plus the rounding of the
    // printed real part.
    EXPECT_LT(best, 1e-4 * std::abs(std::complex<double>(r.real, r.imag)) + 1e-4)
        << r.real << " + " << r.imag << "j";
  }
}

TEST(IibmStrokeTest, BeltStiffnessAlongTheStrokeIsEaOverLengthAndSymmetric) {
  MechanicalNetwork network = MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  const Eigen::Index offset = network.ParameterIndex("carriage_offset_m");
  auto stiffness = [&network](const Eigen::VectorXd& p, const std::string& name) {
    for (const auto& e : network.ElementValues(p)) {
      if (e.name == name) return e.value;
    }
    ADD_FAILURE() << "no element " << name;
    return 0.0;
  };
  std::vector<double> belt_modes_plus, belt_modes_minus;
  for (double s : {-0.25, -0.1, 0.0, 0.1, 0.25}) {
    Eigen::VectorXd p = network.nominal_parameters();
    p[offset] = s;
    EXPECT_NEAR(stiffness(p, "belt_pulley1_carriage"), kEA / (0.6858 + s), 1e-6);
    EXPECT_NEAR(stiffness(p, "belt_carriage_pulley2"), kEA / (0.6858 - s), 1e-6);
    EXPECT_NEAR(stiffness(p, "belt_return_run"), kEA / 1.3716, 1e-6);
  }
  // Mirror symmetry about the centre: swapping the two segments leaves the carriage's total
  // stiffness K1 + K2 unchanged, so the carriage-row diagonal is the same at +s and -s.
  for (double s : {0.1, 0.25, 0.5}) {
    Eigen::VectorXd plus = network.nominal_parameters(), minus = plus;
    plus[offset] = s;
    minus[offset] = -s;
    const StateSpace a = network.AssembleStateSpace(plus);
    const StateSpace b = network.AssembleStateSpace(minus);
    EXPECT_NEAR(a.A(kV, kX), b.A(kV, kX), 1e-12 * std::abs(a.A(kV, kX)));
    // Stiffer towards either end: K1 + K2 = EA (1/(L+s) + 1/(L-s)) grows with |s|.
    EXPECT_LT(a.A(kV, kX), network.AssembleStateSpace().A(kV, kX));
  }
  // The offset cannot reach the pulley: a length <= 0 is rejected.
  Eigen::VectorXd beyond = network.nominal_parameters();
  beyond[offset] = 0.7;
  EXPECT_NE(network.ValidateParameters(beyond), "");
  EXPECT_THROW(network.AssembleStateSpace(beyond), InputError);
}

TEST(IibmStructureTest, FreeStructureCreepsGroundedDoesNot) {
  const MechanicalNetwork free =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model_free_structure.yaml"));
  const MechanicalNetwork grounded =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  auto count = [](const MechanicalNetwork& network, double lo, double hi, int* zeros) {
    const Eigen::VectorXcd poles =
        EigenDecomposeBalanced(network.AssembleStateSpace().A).eigenvalues;
    int in_band = 0;
    *zeros = 0;
    for (Eigen::Index k = 0; k < poles.size(); ++k) {
      if (std::abs(poles[k]) < 1e-6) ++*zeros;
      if (std::abs(poles[k].imag()) < 1e-9 && -poles[k].real() > lo && -poles[k].real() < hi)
        ++in_band;
    }
    return in_band;
  };
  int free_zeros = 0, grounded_zeros = 0;
  // The creep pole: friction b_f drags the free structure, time constant ~1/0.37 s.
  EXPECT_EQ(count(free, 0.3, 0.45, &free_zeros), 1);
  EXPECT_EQ(count(grounded, 0.05, 5.0, &grounded_zeros), 0);
  EXPECT_EQ(free_zeros, 2);
  EXPECT_EQ(grounded_zeros, 1);
}

}  // namespace
}  // namespace frlq
