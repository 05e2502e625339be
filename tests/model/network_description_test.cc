// MechanicalNetwork descriptions: an analytic two-mass case, and bad descriptions that must be
// rejected with an InputError naming the file, the key and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "model/mechanical_network.h"
#include "model/parameter_expression.h"

namespace frlq {
namespace {

constexpr const char* kFile = "inline_test.yaml";

// Two masses on a spring, the first driven by a force u: the analytic case.
const std::string kTwoMass = R"(
parameters:
  m1: {value: 2.0, unit: kg}
  m2: {value: 3.0, unit: kg}
  k: {value: 600.0, unit: N/m}
  c: {value: 1.5, unit: N*s/m}
  g: {value: 2.0, unit: "1"}
coordinates:
  - {name: a, kind: translational, mass: m1}
  - {name: b, kind: translational, mass: m2}
springs:
  - {name: spring, between: [a, b], stiffness: k}
dampers:
  - {name: damper, between: [a, ground], damping: c}
force_input: {coordinate: a, ratio: g}
outputs:
  - {name: b_position_m, quantity: position, coordinate: b, unit: m}
)";

TEST(NetworkDescriptionTest, TwoMassAnalyticMatrices) {
  const MechanicalNetwork network = MechanicalNetwork::LoadString(kTwoMass, kFile);
  const StateSpace system = network.AssembleStateSpace();
  ASSERT_EQ(system.num_states(), 4);  // no motor: no current state
  // x = [xa, va, xb, vb]; va' = (-k xa + k xb - c va + g u)/m1; vb' = (k xa - k xb)/m2.
  Eigen::MatrixXd A(4, 4);
  A << 0, 1, 0, 0, -300, -0.75, 300, 0, 0, 0, 0, 1, 200, 0, -200, 0;
  EXPECT_LT((system.A - A).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(system.B(1, 0), 1.0, 1e-15);  // g/m1
  EXPECT_EQ(system.state_names[0], "a_position_m");
  EXPECT_EQ(system.state_names[3], "b_velocity_m_s");
  // Elastic mode: w^2 = k (1/m1 + 1/m2) = 500 (rad/s)^2 (undamped limit).
  const Eigen::VectorXcd poles = system.A.eigenvalues();
  double best = 1e9;
  for (Eigen::Index i = 0; i < poles.size(); ++i)
    best = std::min(best, std::abs(std::abs(poles[i]) - std::sqrt(500.0)));
  EXPECT_LT(best, 0.05);  // the light damping c shifts |s| by O(c^2): < 0.05 rad/s here
}

TEST(NetworkDescriptionTest, ParameterOverrideChangesAssembly) {
  MechanicalNetwork network = MechanicalNetwork::LoadString(kTwoMass, kFile);
  network.SetNominalParameter("k", 1200.0);
  EXPECT_NEAR(network.AssembleStateSpace().A(3, 0), 400.0, 1e-12);
  EXPECT_EQ(network.ParameterIndex("k"), 2);
  EXPECT_THROW(network.ParameterIndex("nope"), InputError);
}

TEST(ParameterExpressionTest, ArithmeticPrecedenceAndPowers) {
  const std::vector<std::string> names = {"J_m", "J_p", "GR"};
  const ParameterExpression e =
      ParameterExpression::Parse("J_m + J_p / GR^2 - (1 - 2) * -3", names, kFile, "key");
  Eigen::VectorXd p(3);
  p << 0.5, 9.0, 3.0;
  EXPECT_DOUBLE_EQ(e.Evaluate<double>(p), 0.5 + 1.0 - 3.0);
  EXPECT_EQ(e.ReferencedParameters(), (std::vector<Eigen::Index>{0, 1, 2}));
  EXPECT_DOUBLE_EQ(ParameterExpression::Parse("GR^-2", names, kFile, "k").Evaluate<double>(p),
                   1.0 / 9.0);
  EXPECT_DOUBLE_EQ(ParameterExpression::Parse("1.5e3", names, kFile, "k").Evaluate<double>(p),
                   1500.0);
  EXPECT_THROW(ParameterExpression::Parse("J_m +", names, kFile, "k"), InputError);
  EXPECT_THROW(ParameterExpression::Parse("J_m ^ 0.5", names, kFile, "k"), InputError);
  EXPECT_THROW(ParameterExpression::Parse("(J_m", names, kFile, "k"), InputError);
}

// Replaces the first occurrence of `from` in the two-mass description by `to`.
std::string Edit(const std::string& from, const std::string& to) {
  std::string text = kTwoMass;
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "fixture text not found: " << from;
  } else {
    text.replace(at, from.size(), to);
  }
  return text;
}

struct BadCase {
  const char* label;
  std::string text;
  const char* key;    // substring expected in InputError::location()
  const char* value;  // substring expected in InputError::value()
};

class BadDescriptionTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadDescriptionTest, RejectedNamingFileKeyAndValue) {
  const BadCase& bad = GetParam();
  try {
    MechanicalNetwork::LoadString(bad.text, kFile);
    FAIL() << bad.label << ": accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), kFile) << bad.label;
    EXPECT_NE(error.location().find(bad.key), std::string::npos)
        << bad.label << ": location '" << error.location() << "' lacks '" << bad.key << "'; "
        << error.what();
    EXPECT_NE(error.value().find(bad.value), std::string::npos)
        << bad.label << ": value '" << error.value() << "' lacks '" << bad.value << "'; "
        << error.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadDescriptionTest,
    ::testing::Values(
        BadCase{"non-positive mass", Edit("m2: {value: 3.0", "m2: {value: -3.0"),
                "coordinates[1].mass", "m2 = -3"},
        BadCase{"negative stiffness", Edit("k: {value: 600.0", "k: {value: -600.0"),
                "springs[0].stiffness", "k = -600"},
        BadCase{"unknown coordinate", Edit("between: [a, b]", "between: [a, c]"),
                "springs[0].between[1]", "c"},
        BadCase{"unknown parameter", Edit("stiffness: k}", "stiffness: kk}"),
                "springs[0].stiffness", "kk"},
        BadCase{"unused parameter",
                Edit("  g: {value: 2.0", "  unused: {value: 1, unit: m}\n  g: {value: 2.0"),
                "parameters.unused", "unused"},
        BadCase{"unconnected coordinate",
                Edit("  - {name: b, kind: translational, mass: m2}",
                     "  - {name: b, kind: translational, mass: m2}\n"
                     "  - {name: loose, kind: translational, mass: m2}"),
                "coordinates[2]", "loose"},
        BadCase{"duplicate coordinate", Edit("{name: b, kind", "{name: a, kind"),
                "coordinates[1].name", "a"},
        BadCase{"duplicate element", Edit("{name: damper,", "{name: spring,"), "dampers[0].name",
                "spring"},
        BadCase{"unknown key", Edit("stiffness: k}", "stiffness: k, stifness: k}"),
                "springs[0].stifness", ""},
        BadCase{"singular mass matrix", Edit("m2: {value: 3.0", "m2: {value: 3.0e-15"),
                "coordinates[1].mass", "m2 = 3e-15"},
        BadCase{"wrong inertia key", Edit("mass: m1}", "inertia: m1}"), "coordinates[0].inertia",
                "m1"},
        BadCase{"bad kind", Edit("{name: a, kind: translational", "{name: a, kind: linear"),
                "coordinates[0].kind", "linear"},
        BadCase{"no input", Edit("force_input: {coordinate: a, ratio: g}", "# no input"), "motor",
                ""},
        BadCase{"spring with both forms",
                Edit("stiffness: k}", "stiffness: k, axial_rigidity: k, length: m1}"), "springs[0]",
                ""}),
    [](const ::testing::TestParamInfo<BadCase>& case_info) {
      std::string name = case_info.param.label;
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(NetworkDescriptionTest, NegativeLengthAlongStrokeRejected) {
  const std::string text = Edit("stiffness: k}", "axial_rigidity: k, length: \"m1 - 2.5\"}");
  try {
    MechanicalNetwork::LoadString(text, kFile);
    FAIL() << "accepted a negative length";
  } catch (const InputError& error) {
    EXPECT_EQ(error.location(), "springs[0].length");
    EXPECT_NE(error.value().find("-0.5"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace frlq
