#include "linear/state_space.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/input_error.h"

namespace frlq {
namespace {

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

StateSpace NamedTwoByTwo() {
  StateSpace s = MakeStateSpace((Eigen::MatrixXd(2, 2) << 0, 1, -4, -0.4).finished(),
                                (Eigen::MatrixXd(2, 2) << 0, 0, 1, 2).finished(),
                                (Eigen::MatrixXd(3, 2) << 1, 0, 0, 1, 1, 1).finished());
  s.state_names = {"position_m", "velocity_m_s"};
  s.input_names = {"force_n", "disturbance_n"};
  s.output_names = {"position_m", "velocity_m_s", "sum"};
  return s;
}

TEST(StateSpaceTest, MakeStateSpaceFillsZeroFeedthroughAndIsValid) {
  const StateSpace s = NamedTwoByTwo();
  EXPECT_EQ(s.D.rows(), 3);
  EXPECT_EQ(s.D.cols(), 2);
  EXPECT_TRUE(s.D.isZero(0.0));
  std::string error;
  EXPECT_TRUE(s.IsValid(&error)) << error;
  EXPECT_FALSE(s.is_discrete());
}

TEST(StateSpaceTest, IsValidNamesTheBrokenField) {
  StateSpace s = NamedTwoByTwo();
  std::string error;
  s.B = Eigen::MatrixXd::Zero(3, 2);
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_TRUE(Contains(error, "B is 3x2"));

  s = NamedTwoByTwo();
  s.D = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_TRUE(Contains(error, "D is 2x2"));

  s = NamedTwoByTwo();
  s.A(0, 1) = std::nan("");
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_TRUE(Contains(error, "A has non-finite"));

  s = NamedTwoByTwo();
  s.sample_time_s = -1e-3;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_TRUE(Contains(error, "sample_time_s = -0.001"));

  s = NamedTwoByTwo();
  s.input_names = {"only_one"};
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_TRUE(Contains(error, "input_names has 1 entries"));

  EXPECT_THROW(MakeStateSpace(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 1),
                              Eigen::MatrixXd::Zero(1, 2)),
               ContractError);
}

TEST(StateSpaceTest, IndexLookupThrowsOutOfRangeListingAvailableNames) {
  const StateSpace s = NamedTwoByTwo();
  EXPECT_EQ(s.OutputIndex("sum"), 2);
  EXPECT_EQ(s.InputIndex("disturbance_n"), 1);
  EXPECT_EQ(s.StateIndex("velocity_m_s"), 1);
  try {
    s.OutputIndex("carriage_position_m");
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_TRUE(Contains(e.what(), "'carriage_position_m'"));
    EXPECT_TRUE(Contains(e.what(), "'position_m', 'velocity_m_s', 'sum'"));
  }
  EXPECT_THROW(s.InputIndex("voltage_v"), std::out_of_range);
  EXPECT_THROW(s.StateIndex("current_a"), std::out_of_range);
  StateSpace unnamed = NamedTwoByTwo();
  unnamed.state_names.clear();
  EXPECT_THROW(unnamed.StateIndex("position_m"), std::out_of_range);
}

TEST(StateSpaceTest, SubsystemSelectsRowsColumnsAndNames) {
  StateSpace s = NamedTwoByTwo();
  s.D(2, 1) = 5.0;
  const StateSpace sub = s.Subsystem({2, 0}, {1});
  EXPECT_EQ(sub.num_states(), 2);
  EXPECT_EQ(sub.num_inputs(), 1);
  EXPECT_EQ(sub.num_outputs(), 2);
  EXPECT_EQ(sub.B.col(0), s.B.col(1));
  EXPECT_EQ(sub.C.row(0), s.C.row(2));
  EXPECT_EQ(sub.C.row(1), s.C.row(0));
  EXPECT_EQ(sub.D(0, 0), 5.0);
  EXPECT_EQ(sub.input_names, std::vector<std::string>{"disturbance_n"});
  EXPECT_EQ(sub.output_names, (std::vector<std::string>{"sum", "position_m"}));
  std::string error;
  EXPECT_TRUE(sub.IsValid(&error)) << error;
  EXPECT_THROW(s.Subsystem({3}, {0}), ContractError);
  EXPECT_THROW(s.Subsystem({0}, {-1}), ContractError);
}

// Series of two first-order lags a/(s+a) and b/(s+b): the poles are -a and -b, and the DC gain
// is the product of the DC gains.
TEST(StateSpaceTest, SeriesOfTwoLagsHasBothPolesAndProductGain) {
  const double a = 2.0, b = 7.0;
  StateSpace first =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, a),
                     Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 0.5));
  first.state_names = {"x1"};
  StateSpace second =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -b), Eigen::MatrixXd::Constant(1, 1, b),
                     Eigen::MatrixXd::Constant(1, 1, 3.0));
  second.state_names = {"x2"};
  const StateSpace s = Series(first, second);
  std::string error;
  ASSERT_TRUE(s.IsValid(&error)) << error;
  Eigen::VectorXcd poles = Poles(s);
  std::vector<double> re = {poles(0).real(), poles(1).real()};
  std::sort(re.begin(), re.end());
  constexpr double kEigTol = 1e-12;  // 2x2 triangular: eigenvalues exact up to rounding
  EXPECT_NEAR(re[0], -b, kEigTol);
  EXPECT_NEAR(re[1], -a, kEigTol);
  // DC gain: (1 + 0.5) * 3 = 4.5; y = -C A^{-1} B + D.
  const double dc = (-s.C * s.A.inverse() * s.B + s.D)(0, 0);
  EXPECT_NEAR(dc, 4.5, 1e-12);
  EXPECT_EQ(s.state_names, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_THROW(Series(first, NamedTwoByTwo()), ContractError);
}

TEST(StateSpaceTest, StabilityWithMarginsContinuousAndDiscrete) {
  StateSpace s = NamedTwoByTwo();  // poles -0.2 +- j sqrt(3.96)
  EXPECT_TRUE(IsStable(s));
  EXPECT_TRUE(IsStable(s, 0.19));
  EXPECT_FALSE(IsStable(s, 0.21));
  s.A(1, 1) = 0.0;  // undamped: poles on the axis are not stable
  EXPECT_FALSE(IsStable(s));
  StateSpace d = MakeStateSpace(Eigen::Vector2d(0.5, -0.95).asDiagonal().toDenseMatrix(),
                                Eigen::MatrixXd::Ones(2, 1), Eigen::MatrixXd::Ones(1, 2));
  d.sample_time_s = 0.01;
  EXPECT_TRUE(IsStable(d));
  EXPECT_TRUE(IsStable(d, 0.04));
  EXPECT_FALSE(IsStable(d, 0.06));
}

// Poles of a badly scaled matrix with known eigenvalues: D diag-block D^{-1} where the scaling
// spans 2^-20..2^30 (exactly representable, so the eigenvalues of the stored A are exact).
TEST(StateSpaceTest, PolesOfBadlyScaledSimilarityAreAccurate) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4, 4);
  J << -1, 100, 0, 0, -100, -1, 0, 0, 0, 0, -1e3, 1, 0, 0, 0, -5e3;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(4, 4);
  Q(0, 2) = 1.0;  // unit upper triangular: exact inverse
  Q(1, 3) = 1.0;
  Eigen::MatrixXd Qinv = Eigen::MatrixXd::Identity(4, 4);
  Qinv(0, 2) = -1.0;
  Qinv(1, 3) = -1.0;
  const Eigen::Vector4d d(std::ldexp(1.0, -20), 1.0, std::ldexp(1.0, 30), std::ldexp(1.0, 10));
  const Eigen::MatrixXd A = d.asDiagonal() * Q * J * Qinv * d.cwiseInverse().asDiagonal();
  const StateSpace s = MakeStateSpace(A, Eigen::MatrixXd::Ones(4, 1), Eigen::MatrixXd::Ones(1, 4));
  const Eigen::VectorXcd poles = Poles(s);
  const std::vector<std::complex<double>> expected = {{-1, 100}, {-1, -100}, {-1e3, 0}, {-5e3, 0}};
  // Relative accuracy of well-conditioned eigenvalues after balancing: a few hundred eps.
  constexpr double kRelTol = 1e-12;
  for (const auto& e : expected) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < poles.size(); ++i) best = std::min(best, std::abs(poles(i) - e));
    EXPECT_LT(best, kRelTol * std::abs(e)) << e;
  }
}

}  // namespace
}  // namespace frlq
