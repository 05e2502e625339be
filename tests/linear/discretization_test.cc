#include "linear/discretization.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "linear/frequency_response.h"

namespace frlq {
namespace {

using Complex = std::complex<double>;

double OneNorm(const Eigen::MatrixXd& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); }

double RelativeOneNormError(const Eigen::MatrixXd& X, const Eigen::MatrixXd& reference) {
  return OneNorm(X - reference) / OneNorm(reference);
}

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j) {
  Eigen::MatrixXd M(j.size(), j[0].size());
  for (std::size_t r = 0; r < j.size(); ++r) {
    for (std::size_t c = 0; c < j[r].size(); ++c) M(r, c) = j[r][c].get<double>();
  }
  return M;
}

nlohmann::json LoadJson(const std::string& name) {
  std::ifstream in(std::string(FRLQ_SOURCE_DIR) + "/tests/data/linear/" + name);
  EXPECT_TRUE(in.good()) << "missing tests/data/linear/" << name;
  return nlohmann::json::parse(in);
}

// Closed-form exponentials: a handful of flops each, so agreement to ~10 eps of the norm is
// expected from a backward-stable expm (Higham 2005 bounds the backward error by the unit
// roundoff; forward error then scales with the condition of e^M, ~||M|| for these).
constexpr double kClosedFormRelTol = 1e-13;

TEST(MatrixExponentialTest, RotationGenerator) {
  for (double wt : {0.001, 0.3, 1.0, 2.5, 10.0, 100.0}) {
    Eigen::MatrixXd M(2, 2);
    M << 0.0, wt, -wt, 0.0;
    Eigen::MatrixXd expected(2, 2);
    expected << std::cos(wt), std::sin(wt), -std::sin(wt), std::cos(wt);
    // The squarings for ||M|| = 100 multiply the rounding by ~2^5 squarings * ||M||.
    const double tol = kClosedFormRelTol * std::max(1.0, wt);
    EXPECT_LT(RelativeOneNormError(MatrixExponential(M), expected), tol) << "w t = " << wt;
  }
}

TEST(MatrixExponentialTest, DiagonalizableMatrixEqualsVExpDVinv) {
  Eigen::MatrixXd V(3, 3);
  V << 1, 2, 0, 0, 1, 3, 1, 0, 1;
  const Eigen::Vector3d d(-0.5, 1.2, -3.0);
  const Eigen::MatrixXd Vinv = V.inverse();
  const Eigen::MatrixXd M = V * d.asDiagonal() * Vinv;
  const Eigen::MatrixXd expected = V * d.array().exp().matrix().asDiagonal() * Vinv;
  // cond(V) ~ 10 enters both sides.
  EXPECT_LT(RelativeOneNormError(MatrixExponential(M), expected), 10 * kClosedFormRelTol);
}

TEST(MatrixExponentialTest, NonNormalTriangularAndTrivialCases) {
  // expm([a b; 0 d]) = [e^a, b (e^a - e^d)/(a - d); 0, e^d].
  const double a = -1.0, b = 1e4, dd = -2.0;
  Eigen::MatrixXd M(2, 2);
  M << a, b, 0.0, dd;
  Eigen::MatrixXd expected(2, 2);
  expected << std::exp(a), b * (std::exp(a) - std::exp(dd)) / (a - dd), 0.0, std::exp(dd);
  const Eigen::MatrixXd E = MatrixExponential(M);
  // ||M||_1 = 1e4 needs 11 squarings, and the exponential of this non-normal matrix has
  // condition ~||M||: the error bound is ~1e4 eps. Measured 1.7e-13.
  constexpr double kNonNormalRelTol = 1e-12;
  EXPECT_LT(std::abs(E(0, 1) - expected(0, 1)) / expected(0, 1), kNonNormalRelTol);
  EXPECT_LT(std::abs(E(0, 0) - expected(0, 0)) / expected(0, 0), kNonNormalRelTol);
  EXPECT_LT(std::abs(E(1, 1) - expected(1, 1)) / expected(1, 1), kNonNormalRelTol);
  EXPECT_EQ(E(1, 0), 0.0);
  EXPECT_TRUE(MatrixExponential(Eigen::MatrixXd::Zero(3, 3)).isIdentity(0.0));
  EXPECT_EQ(MatrixExponential(Eigen::MatrixXd(0, 0)).size(), 0);
  EXPECT_THROW(MatrixExponential(Eigen::MatrixXd::Zero(2, 3)), ContractError);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 2);
  bad(0, 0) = std::nan("");
  EXPECT_THROW(MatrixExponential(bad), ContractError);
}

// Property: e^M e^{-M} = I and det e^M = e^{trace M}.
TEST(MatrixExponentialTest, InverseAndDeterminantProperties) {
  std::srand(3);
  const Eigen::MatrixXd M = 2.0 * Eigen::MatrixXd::Random(6, 6);
  const Eigen::MatrixXd E = MatrixExponential(M);
  const Eigen::MatrixXd Einv = MatrixExponential(-M);
  EXPECT_LT(OneNorm(E * Einv - Eigen::MatrixXd::Identity(6, 6)), 1e-12);
  EXPECT_NEAR(std::log(E.determinant()), M.trace(), 1e-11);
}

// Property: sizes up to 16 run a zero-padded fixed-size kernel; the dynamic kernel (sizes > 16)
// is the reference. A block-diagonal [M 0; 0 0] of size 17 takes the dynamic path with the same
// 1-norm (same Pade degree and squarings) and the same balancing of M, so its top-left block
// must agree with the fixed-size result to rounding. 60 seeded draws, sizes 1..16, norms from
// 1e-3 to ~50 (all Pade degrees, with squarings), some badly scaled (balancing active).
TEST(MatrixExponentialTest, FixedSizeKernelAgreesWithTheDynamicOne) {
  std::srand(20261218);
  constexpr double kRoundingTol = 1e-13;  // normwise, relative; both backward stable to ~eps
  for (int draw = 0; draw < 60; ++draw) {
    const Eigen::Index n = 1 + draw % 16;
    const double scale = std::pow(10.0, -3.0 + 4.7 * (std::rand() / static_cast<double>(RAND_MAX)));
    Eigen::MatrixXd M = scale * Eigen::MatrixXd::Random(n, n) / static_cast<double>(n);
    if (draw % 5 == 0) {  // badly scaled: D M D^-1 with D spanning 1e-3..1e3
      Eigen::VectorXd d(n);
      for (Eigen::Index i = 0; i < n; ++i) d[i] = std::pow(10.0, -3.0 + 6.0 * i / std::max<Eigen::Index>(1, n - 1));
      M = d.asDiagonal() * M * d.cwiseInverse().asDiagonal();
    }
    Eigen::MatrixXd padded = Eigen::MatrixXd::Zero(17, 17);
    padded.topLeftCorner(n, n) = M;
    const Eigen::MatrixXd fixed = MatrixExponential(M);
    const Eigen::MatrixXd dynamic = MatrixExponential(padded).topLeftCorner(n, n);
    EXPECT_LT(RelativeOneNormError(fixed, dynamic), kRoundingTol) << "draw " << draw << ", n " << n;
  }
}

// Reference values from scipy.linalg.expm (tests/data/linear/README.md): norms from 0.01 to ~60
// (covering Pade degrees 3, 5, 7, 9, 13 with squarings), a strongly non-normal matrix, a
// badly scaled D M D^{-1} (entries 1e-10..1e10) and the stiff chain's ZOH generator (norm 1e10).
TEST(MatrixExponentialTest, MatchesScipyReference) {
  const nlohmann::json data = LoadJson("expm_reference.json");
  ASSERT_GE(data["cases"].size(), 8u);
  for (const auto& c : data["cases"]) {
    const std::string name = c["name"].get<std::string>();
    const Eigen::MatrixXd M = MatrixFromJson(c["matrix"]);
    const Eigen::MatrixXd reference = MatrixFromJson(c["expm"]);
    const Eigen::MatrixXd E = MatrixExponential(M);
    // Both implementations are backward stable to ~eps; forward differences scale with the
    // condition number of the exponential, which for these cases is at most ~1e3 (the stiff
    // generator's fast modes are damped to 0 and contribute nothing). 1e-11 normwise.
    constexpr double kScipyRelTol = 1e-11;
    const double error = RelativeOneNormError(E, reference);
    EXPECT_LT(error, kScipyRelTol) << name;
    std::cout << name << ": relative 1-norm difference to scipy " << error << "\n";
  }
}

TEST(DiscretizeZeroOrderHoldTest, DoubleIntegratorIsExact) {
  const StateSpace c = MakeStateSpace((Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(),
                                      (Eigen::MatrixXd(2, 1) << 0, 1).finished(),
                                      (Eigen::MatrixXd(1, 2) << 1, 0).finished());
  for (double T : {1e-3, 0.1, 2.0}) {
    const StateSpace d = DiscretizeZeroOrderHold(c, T);
    EXPECT_EQ(d.sample_time_s, T);
    // The Pade approximant of a nilpotent generator is exact up to rounding.
    constexpr double kTol = 1e-15;
    EXPECT_NEAR(d.A(0, 0), 1.0, kTol);
    EXPECT_NEAR(d.A(0, 1), T, kTol * T);
    EXPECT_NEAR(d.A(1, 0), 0.0, kTol);
    EXPECT_NEAR(d.A(1, 1), 1.0, kTol);
    EXPECT_NEAR(d.B(0, 0), T * T / 2.0, kTol * T * T);
    EXPECT_NEAR(d.B(1, 0), T, kTol * T);
    EXPECT_EQ(d.C, c.C);
    EXPECT_EQ(d.D, c.D);
  }
}

TEST(DiscretizeZeroOrderHoldTest, FirstOrderLagAndNamesKept) {
  const double tau = 0.02, T = 1e-3;
  StateSpace c = MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau),
                                Eigen::MatrixXd::Constant(1, 1, 1.0 / tau),
                                Eigen::MatrixXd::Constant(1, 1, 1.0));
  c.state_names = {"x"};
  c.input_names = {"u"};
  c.output_names = {"y"};
  const StateSpace d = DiscretizeZeroOrderHold(c, T);
  EXPECT_NEAR(d.A(0, 0), std::exp(-T / tau), 1e-15);
  EXPECT_NEAR(d.B(0, 0), 1.0 - std::exp(-T / tau), 1e-15);
  EXPECT_EQ(d.state_names, c.state_names);
  EXPECT_EQ(d.input_names, c.input_names);
  EXPECT_EQ(d.output_names, c.output_names);
  EXPECT_THROW(DiscretizeZeroOrderHold(d, T), ContractError);  // already discrete
  EXPECT_THROW(DiscretizeZeroOrderHold(c, 0.0), ContractError);
  EXPECT_THROW(DiscretizeZeroOrderHold(c, -1e-3), ContractError);
}

// Property on the stiff chain: poles map as z = e^{sT} (so |z| < 1 for a stable system), and
// the result matches scipy's expm of the augmented generator.
TEST(DiscretizeZeroOrderHoldTest, StiffChainPolesMapInsideUnitCircle) {
  const nlohmann::json chain = LoadJson("stiff_chain_response.json");
  const StateSpace c = MakeStateSpace(MatrixFromJson(chain["A"]), MatrixFromJson(chain["B"]),
                                      MatrixFromJson(chain["C"]));
  ASSERT_TRUE(IsStable(c));
  const double T = 1e-4;  // same as the stiff_chain_zoh_augmented reference case
  const StateSpace d = DiscretizeZeroOrderHold(c, T);
  EXPECT_TRUE(IsStable(d));
  const Eigen::VectorXcd zc = Poles(c);
  const Eigen::VectorXcd zd = Poles(d);
  for (Eigen::Index i = 0; i < zc.size(); ++i) {
    const Complex expected = std::exp(zc(i) * T);
    double best = 1e300;
    for (Eigen::Index j = 0; j < zd.size(); ++j) best = std::min(best, std::abs(zd(j) - expected));
    // Poles of the lightly damped slow modes sit near z = 1 with |z| = 1 - 5e-10; the map is
    // checked to 1e-9 absolute (eigenvalues of Ad are perturbed by ~eps ||Ad|| ~ 1e-12 for the
    // slow modes, fast modes map to ~0).
    EXPECT_LT(best, 1e-9) << zc(i);
  }
  for (Eigen::Index j = 0; j < zd.size(); ++j) EXPECT_LT(std::abs(zd(j)), 1.0);
  // The reference document is bound to a local: a range-for over `LoadJson(...)["cases"]` would
  // iterate a reference into a destroyed temporary (found by AddressSanitizer).
  const nlohmann::json reference = LoadJson("expm_reference.json");
  int matched = 0;
  for (const auto& cs : reference.at("cases")) {
    if (cs["name"] != "stiff_chain_zoh_augmented") continue;
    ++matched;
    const Eigen::MatrixXd E = MatrixFromJson(cs["expm"]);
    const Eigen::Index n = c.num_states();
    EXPECT_LT(RelativeOneNormError(d.A, E.topLeftCorner(n, n)), 1e-11);
    EXPECT_LT(RelativeOneNormError(d.B, E.topRightCorner(n, 1)), 1e-11);
  }
  EXPECT_EQ(matched, 1) << "expm_reference.json must hold the stiff_chain_zoh_augmented case";
}

StateSpace LightlyDampedSecondOrder(double wn, double zeta) {
  return MakeStateSpace((Eigen::MatrixXd(2, 2) << 0, 1, -wn * wn, -2 * zeta * wn).finished(),
                        (Eigen::MatrixXd(2, 1) << 0, wn * wn).finished(),
                        (Eigen::MatrixXd(1, 2) << 1, 0).finished());
}

// The bilinear map s = (2/T)(z-1)/(z+1) sends z = e^{jwT} to s = j (2/T) tan(wT/2): the discrete
// response at w equals the continuous one at the warped frequency. With prewarping at w0 the
// responses coincide exactly at w0.
TEST(DiscretizeTustinTest, FrequencyWarpingAndPrewarping) {
  const double wn = 300.0, zeta = 0.05, T = 1e-3;
  const StateSpace c = LightlyDampedSecondOrder(wn, zeta);
  const StateSpace d = DiscretizeTustin(c, T);
  EXPECT_EQ(d.sample_time_s, T);
  const FrequencyResponseEvaluator continuous(c), discrete(d);
  // A 2-state system: a few ulps times the resonance peak factor 1/(2 zeta) = 10.
  constexpr double kTustinRelTol = 1e-12;
  for (double w : {1.0, 50.0, 280.0, 300.0, 1000.0, 3000.0}) {
    const Complex hd = discrete.Evaluate(w)(0, 0);
    const Complex hc = continuous.Evaluate(2.0 / T * std::tan(w * T / 2.0))(0, 0);
    EXPECT_LT(std::abs(hd - hc), kTustinRelTol * std::abs(hc)) << w;
  }
  const double w0 = wn;
  const StateSpace p = DiscretizeTustin(c, T, w0);
  const Complex hp = FrequencyResponseEvaluator(p).Evaluate(w0)(0, 0);
  const Complex hc0 = continuous.Evaluate(w0)(0, 0);
  EXPECT_LT(std::abs(hp - hc0), kTustinRelTol * std::abs(hc0));
  // Without prewarping the resonance is shifted, so the two differ visibly at w0.
  EXPECT_GT(std::abs(discrete.Evaluate(w0)(0, 0) - hc0), 1e-3 * std::abs(hc0));
  // DC gain is preserved by the bilinear map (z = 1 <-> s = 0).
  EXPECT_NEAR(std::abs(discrete.Evaluate(0.0)(0, 0)), 1.0, 1e-12);
  EXPECT_TRUE(IsStable(d));
  EXPECT_THROW(DiscretizeTustin(c, T, 4000.0), ContractError);  // beyond Nyquist pi/T
  EXPECT_THROW(DiscretizeTustin(d, T), ContractError);
}

}  // namespace
}  // namespace frlq
