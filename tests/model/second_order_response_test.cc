// The templated second-order frequency response against the state-space frequency response
// (T = double), and its derivatives with T = ceres::Jet against central differences.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "linear/frequency_response.h"
#include "model/mechanical_network.h"
#include "model/second_order_model.h"
#include "testing/iibm.h"

namespace frlq {
namespace {

// Agreement of two different solution paths (real 2n×2n LU on the dynamic stiffness vs
// balanced Hessenberg solve on the 13-state A). Both are backward stable; the response spans
// ~1e-12..1 across 0.01..1e4 Hz, so compare relative to |H|. 1e-7 leaves room for the
// conditioning near the lightly damped belt resonances (zeta ~ 1e-3).
constexpr double kPathAgreementRelTol = 1e-7;

std::vector<double> Frequencies() {
  std::vector<double> omega;
  const Eigen::VectorXd grid = LogSpace(0.05, 6e4, 300);
  for (Eigen::Index k = 0; k < grid.size(); ++k) omega.push_back(grid[k]);
  // Exactly at the modes too.
  for (double w : {14.126, 26.795, 34.459, 1663.5, 20254.0}) omega.push_back(w);
  return omega;
}

TEST(SecondOrderResponseTest, MatchesStateSpaceResponseForEveryOutput) {
  const MechanicalNetwork network =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  const Eigen::VectorXd p = network.nominal_parameters();
  const SecondOrderModel<double> model = network.AssembleSecondOrder<double>(p);
  const StateSpace system = network.AssembleStateSpace(p);
  const std::vector<double> omega = Frequencies();
  const Eigen::VectorXd omega_vector =
      Eigen::Map<const Eigen::VectorXd>(omega.data(), static_cast<Eigen::Index>(omega.size()));
  for (int output = 0; output < model.num_outputs(); ++output) {
    const std::vector<ComplexResponse<double>> direct =
        SecondOrderFrequencyResponse(model, omega, output);
    const Eigen::VectorXcd reference = FrequencyResponse(system, omega_vector, output, 0);
    ASSERT_EQ(direct.size(), omega.size());
    for (std::size_t k = 0; k < omega.size(); ++k) {
      const std::complex<double> h(direct[k].real, direct[k].imag);
      const std::complex<double> r = reference[static_cast<Eigen::Index>(k)];
      EXPECT_LE(std::abs(h - r), kPathAgreementRelTol * std::abs(r))
          << model.output_names[static_cast<std::size_t>(output)] << " at " << omega[k]
          << " rad/s: " << h << " vs " << r;
    }
  }
}

TEST(SecondOrderResponseTest, ForceInputTwoMassAnalytic) {
  // One mass m on a spring k and damper c to ground, force input: x/u = 1/(k - w^2 m + j w c).
  const std::string text = R"(
parameters:
  m: {value: 2.0, unit: kg}
  k: {value: 800.0, unit: N/m}
  c: {value: 4.0, unit: N*s/m}
coordinates:
  - {name: x, kind: translational, mass: m}
springs:
  - {name: s, between: [x, ground], stiffness: k}
dampers:
  - {name: d, between: [ground, x], damping: c}
force_input: {coordinate: x}
outputs:
  - {name: x_m, quantity: position, coordinate: x, unit: m}
  - {name: v_m_s, quantity: velocity, coordinate: x, unit: m/s}
)";
  const MechanicalNetwork network = MechanicalNetwork::LoadString(text, "single_mass.yaml");
  const SecondOrderModel<double> model =
      network.AssembleSecondOrder<double>(network.nominal_parameters());
  const std::vector<double> omega = {1.0, 20.0, 100.0};
  const auto position = SecondOrderFrequencyResponse(model, omega, 0);
  const auto velocity = SecondOrderFrequencyResponse(model, omega, 1);
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const double w = omega[k];
    const std::complex<double> expected = 1.0 / std::complex<double>(800.0 - 2.0 * w * w, 4.0 * w);
    EXPECT_LT(std::abs(std::complex<double>(position[k].real, position[k].imag) - expected),
              1e-14 * std::abs(expected));
    const std::complex<double> expected_v = std::complex<double>(0.0, w) * expected;
    EXPECT_LT(std::abs(std::complex<double>(velocity[k].real, velocity[k].imag) - expected_v),
              1e-14 * std::abs(expected_v));
  }
}

// Derivatives by automatic differentiation (what identification uses) against central
// differences of the double instantiation, for every parameter, at a few frequencies.
TEST(SecondOrderResponseTest, JetDerivativesMatchCentralDifferences) {
  const MechanicalNetwork network =
      MechanicalNetwork::LoadFile(testing::IibmProblemFile("model.yaml"));
  const Eigen::VectorXd p = network.nominal_parameters();
  const Eigen::Index num = network.num_parameters();
  constexpr int kMaxJet = 32;
  ASSERT_LE(num, kMaxJet);
  using Jet = ceres::Jet<double, kMaxJet>;
  Eigen::Matrix<Jet, Eigen::Dynamic, 1> pj(num);
  for (Eigen::Index k = 0; k < num; ++k) pj[k] = Jet(p[k], static_cast<int>(k));
  const std::vector<double> omega = {2.0, 30.0, 300.0};
  const int output = 0;  // carriage position
  const auto jet_response =
      SecondOrderFrequencyResponse(network.AssembleSecondOrder<Jet>(pj), omega, output);
  for (Eigen::Index k = 0; k < num; ++k) {
    // Compare the first-order change J_k h_k with the central difference (H(p + h) -
    // H(p - h))/2 over a relative step 1e-4 (absolute 1e-4 m for the zero carriage offset).
    // Truncation error is O(h^3) ~ 1e-12 |H|, round-off ~ 1e-16 cond |H| with the real 2n×2n
    // system's condition number ~1e8: both far below the 1e-7 |H| + 1e-4 |change| bound, while
    // a wrong derivative (factor, sign) misses it by orders of magnitude.
    const double h = p[k] != 0.0 ? 1e-4 * std::abs(p[k]) : 1e-4;
    Eigen::VectorXd plus = p, minus = p;
    plus[k] += h;
    minus[k] -= h;
    const auto rp =
        SecondOrderFrequencyResponse(network.AssembleSecondOrder<double>(plus), omega, output);
    const auto rm =
        SecondOrderFrequencyResponse(network.AssembleSecondOrder<double>(minus), omega, output);
    for (std::size_t f = 0; f < omega.size(); ++f) {
      const std::complex<double> change(0.5 * (rp[f].real - rm[f].real),
                                        0.5 * (rp[f].imag - rm[f].imag));
      const std::complex<double> predicted(jet_response[f].real.v[k] * h,
                                           jet_response[f].imag.v[k] * h);
      const double magnitude = std::hypot(jet_response[f].real.a, jet_response[f].imag.a);
      EXPECT_LE(std::abs(predicted - change), 1e-7 * magnitude + 1e-4 * std::abs(change))
          << network.parameter_names()[static_cast<std::size_t>(k)] << " at " << omega[f]
          << " rad/s: predicted " << predicted << ", central difference " << change;
    }
  }
}

}  // namespace
}  // namespace frlq
