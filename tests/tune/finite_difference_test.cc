#include "tune/finite_difference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/input_error.h"
#include "testing/optimization_problems.h"

namespace frlq {
namespace {

// A smooth R^2 -> R^2 function with a hand-derived Jacobian:
//   F(x) = [exp(x1) sin(x2), x1² x2 + 3 x2]
//   J    = [[exp(x1) sin(x2), exp(x1) cos(x2)], [2 x1 x2, x1² + 3]].
Eigen::VectorXd Function(const Eigen::VectorXd& x) {
  return Eigen::Vector2d(std::exp(x[0]) * std::sin(x[1]), x[0] * x[0] * x[1] + 3.0 * x[1]);
}
Eigen::MatrixXd Jacobian(const Eigen::VectorXd& x) {
  Eigen::Matrix2d J;
  J << std::exp(x[0]) * std::sin(x[1]), std::exp(x[0]) * std::cos(x[1]), 2.0 * x[0] * x[1],
      x[0] * x[0] + 3.0;
  return J;
}

// Second-order formulas with h = eps^(1/3)·max(|x|,1) have truncation ~h²|f'''|
// and round-off ~eps|f|/h, both ~4e-11 relative for O(1) derivatives; 1e-8
// leaves a wide margin yet is far below the 1e-4 a first-order or wrong formula
// would give at this step.
constexpr double kFiniteDifferenceTolerance = 1e-8;

TEST(FiniteDifferenceTest, CentralDifferencesMatchAnalyticJacobianInTheInterior) {
  const Eigen::Vector2d x(0.3, -0.7), lower(-1.0, -1.0), upper(1.0, 1.0);
  int calls = 0;
  const auto counted = [&](const Eigen::VectorXd& at) {
    ++calls;
    return Function(at);
  };
  const FiniteDifferenceJacobian fd =
      ComputeFiniteDifferenceJacobian(counted, x, Function(x), lower, upper);
  EXPECT_EQ(fd.num_evaluations, 4);  // 2 per variable for central differences
  EXPECT_EQ(calls, 4);
  EXPECT_LT((fd.jacobian - Jacobian(x)).cwiseAbs().maxCoeff(), kFiniteDifferenceTolerance);
}

TEST(FiniteDifferenceTest, OneSidedStepsAtBoundsStayInsideAndAreAccurate) {
  const Eigen::Vector2d lower(0.3, -1.0), upper(2.0, -0.7);
  const Eigen::Vector2d x(0.3,
                          -0.7);  // x1 at its lower bound, x2 at its upper bound
  std::vector<Eigen::VectorXd> points;
  const auto recorded = [&](const Eigen::VectorXd& at) {
    points.push_back(at);
    return Function(at);
  };
  const FiniteDifferenceJacobian fd =
      ComputeFiniteDifferenceJacobian(recorded, x, Function(x), lower, upper);
  ASSERT_FALSE(points.empty());
  for (const Eigen::VectorXd& p : points) {
    EXPECT_TRUE((p.array() >= lower.array()).all() && (p.array() <= upper.array()).all())
        << "evaluated outside the bounds at " << p.transpose();
  }
  EXPECT_GE(points[0][0], x[0]);  // forward side for x1 (at its lower bound)
  EXPECT_LE(points[2][1], x[1]);  // backward side for x2 (at its upper bound)
  EXPECT_LT((fd.jacobian - Jacobian(x)).cwiseAbs().maxCoeff(), kFiniteDifferenceTolerance);
}

TEST(FiniteDifferenceTest, ShrinksTheStepWhenTheBoundRangeIsTiny) {
  // Range 1e-6 < 2h ≈ 1.2e-5: the step shrinks to half the room (5e-7). The
  // truncation error then is even smaller, the round-off ~eps/5e-7 ≈ 4.4e-10
  // relative; 1e-7 has margin.
  constexpr double kTinyRangeTolerance = 1e-7;
  const Eigen::Vector2d x(0.5, 0.2), lower(0.5, 0.2 - 1e-6), upper(0.5 + 1e-6, 0.2);
  const FiniteDifferenceJacobian fd =
      ComputeFiniteDifferenceJacobian(Function, x, Function(x), lower, upper);
  EXPECT_LT((fd.jacobian - Jacobian(x)).cwiseAbs().maxCoeff(), kTinyRangeTolerance);
}

TEST(FiniteDifferenceTest, RejectsPointsOutsideTheBoundsAndFixedVariables) {
  const Eigen::Vector2d lower(0.0, 0.0), upper(1.0, 1.0);
  EXPECT_THROW(ComputeFiniteDifferenceJacobian(Function, Eigen::Vector2d(1.5, 0.5),
                                               Eigen::Vector2d::Zero(), lower, upper),
               ContractError);
  const Eigen::Vector2d fixed(0.5, 0.5);
  EXPECT_THROW(ComputeFiniteDifferenceJacobian(Function, fixed, Function(fixed), fixed, fixed),
               ContractError);
}

TEST(FiniteDifferenceTest, OptionsValidationNamesTheField) {
  FiniteDifferenceOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.relative_step = 0.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("relative_step = 0.5"), std::string::npos) << error;
  EXPECT_NE(error.find("(0, 0.1]"), std::string::npos) << error;
  options = FiniteDifferenceOptions();
  options.typical_scale = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("typical_scale = -1"), std::string::npos) << error;
}

TEST(GradientCheckTest, AnalyticGradientsAgreeWithFiniteDifferences) {
  // Rosenbrock at a generic point and HS35 (objective + one constraint) at its
  // start.
  testing::RosenbrockProblem rosenbrock;
  const GradientCheckResult r = CheckGradients(rosenbrock, Eigen::Vector2d(-0.8, 0.9));
  EXPECT_LT(r.max_relative_error, kFiniteDifferenceTolerance);
  EXPECT_EQ(r.worst_relative_error_per_variable.size(), 2);
  EXPECT_NEAR(r.analytic_objective_gradient[1], 200.0 * (0.9 - 0.64), 1e-12);

  testing::Hs35Problem hs35;
  const GradientCheckResult h = CheckGradients(hs35, Eigen::Vector3d(0.5, 0.5, 0.0));  // x3 at 0
  EXPECT_LT(h.max_relative_error, kFiniteDifferenceTolerance);
  EXPECT_EQ(h.constraint_relative_error.rows(), 1);
  EXPECT_EQ(h.constraint_relative_error.cols(), 3);
}

// Property: a deliberately wrong derivative is detected and located.
class WrongGradientProblem : public testing::Hs35Problem {
 public:
  Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd&) override {
    return Eigen::RowVector3d(1.0, 1.0, 2.2);  // d g / d x3 is 2, not 2.2
  }
};

TEST(GradientCheckTest, DetectsAndLocatesAWrongJacobianEntry) {
  WrongGradientProblem problem;
  const GradientCheckResult result =
      CheckGradients(problem, Eigen::Vector3d(1.0, 0.5, 0.8));  // no zero derivative
  EXPECT_NEAR(result.max_relative_error, 0.2 / 2.2, 1e-6);
  EXPECT_EQ(result.worst_function, 0);
  EXPECT_EQ(result.worst_variable, 2);
  EXPECT_LT(result.worst_relative_error_per_variable[0], kFiniteDifferenceTolerance);
  EXPECT_NEAR(result.worst_relative_error_per_variable[2], 0.2 / 2.2, 1e-6);
}

TEST(GradientCheckTest, RequiresAnalyticGradients) {
  testing::RosenbrockProblem problem(/*with_gradients=*/false);
  EXPECT_THROW(CheckGradients(problem, Eigen::Vector2d(0.0, 0.0)), ContractError);
}

}  // namespace
}  // namespace frlq
