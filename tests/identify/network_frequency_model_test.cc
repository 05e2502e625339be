// NetworkFrequencyModel's default evaluation (kDirectSolve: elimination in doubles, derivatives
// by the adjoint of the same LU factors). Oracles: (1) analytic, the torque-driven two-mass belt
// drive's motor-velocity response written out by hand, values and Jet derivatives (the formula
// itself evaluated with Jets); (2) property over seeded random parameter draws of three models
// (IIBM grounded and free structure, two-mass belt drive), every free parameter moved by a factor
// U(0.6, 1.4) and the frequencies 0.1-500 Hz: kDirectSolve agrees with the elimination carried
// out in Jets (kJetElimination), values and derivatives, doubles and Jets; (3) the per-point
// calls a robust loss makes (one frequency per call, the assembly cached) agree with a sweep.
#include "identify/network_frequency_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "model/mechanical_network.h"
#include "testing/iibm.h"
#include "testing/synthetic_frequency_data.h"

namespace frlq {
namespace {

// Both evaluations are exact up to rounding (the same equations; one differentiates the
// elimination, the other solves the adjoint with the same factors). Measured worst
// disagreement over the draws: 6.9e-11 (IIBM grounded), 4.2e-11 (free structure), and 1.9e-9
// values / 2.2e-9 derivatives on the two-mass drive below ~1 rad/s, where the dynamic stiffness
// is the belt's singular K plus a tiny w^2 M (condition ~1e7): there BOTH eliminations are
// ~1e-9 from the closed form (TwoMassBeltDriveMatchesTheClosedForm measures it), a limit of
// solving Z q = f in doubles, not of either method. 1e-8 is 5x the worst measured and still
// catches any formula or sign error (those are O(1)). Derivatives are compared on the
// d ln H / d ln p scale the fit uses.
constexpr double kRelativeTolerance = 1e-8;
// The double path and the value part of the Jet path do the same elimination; the motor terms'
// products may be contracted into FMAs differently (ulps), which the condition of Z amplifies
// (worst measured 2.8e-11).
constexpr double kSamePathTolerance = 1e-9;
constexpr int kNumDraws = 20;

std::string TwoMassFile() {
  return std::string(FRLQ_SOURCE_DIR) + "/tests/data/identify/two_mass_belt_drive.yaml";
}

// Motor velocity / torque of the two-mass belt drive (tests/data/identify/two_mass_belt_drive.yaml):
//   J s^2 th + b_m s th + r Zb (r th - x) = T,   M s^2 x + b_L s x + Zb (x - r th) = 0,
// Zb = k + c s, so  H = s / (J s^2 + b_m s + r^2 Zb (M s^2 + b_L s) / (M s^2 + b_L s + Zb)).
// p = [J_m, M_L, k_belt, c_belt, b_m, b_L]; r fixed.
template <typename T>
Complex<T> TwoMassResponse(const std::vector<T>& p, double r, double w) {
  const Complex<T> s{T(0.0), T(w)};
  const Complex<T> one{T(1.0), T(0.0)};
  const auto scalar = [](const T& x) { return Complex<T>{x, T(0.0)}; };
  const Complex<T> zb = scalar(p[2]) + scalar(p[3]) * s;
  const Complex<T> load = scalar(p[1]) * s * s + scalar(p[5]) * s;
  const Complex<T> r2{T(r * r), T(0.0)};
  const Complex<T> denominator =
      scalar(p[0]) * s * s + scalar(p[4]) * s + r2 * zb * load / (load + zb);
  return s * (one / denominator);
}

TEST(NetworkFrequencyModelTest, TwoMassBeltDriveMatchesTheClosedForm) {
  const std::vector<std::string> free = {"J_m", "M_L", "k_belt", "c_belt", "b_m", "b_L"};
  const MechanicalNetwork network = MechanicalNetwork::LoadFile(TwoMassFile());
  const NetworkFrequencyModel model(network, free, "motor_velocity_rad_s");
  const NetworkFrequencyModel reference(network, free, "motor_velocity_rad_s", Eigen::VectorXd(),
                                        EvaluationMethod::kJetElimination);
  const std::vector<double> omega = testing::LogSpacedOmega(0.1, 1000.0, 200);
  const std::vector<double> base = model.BaseFreeValues();
  std::mt19937_64 generator(7);
  std::uniform_real_distribution<double> factor(0.6, 1.4);
  double worst[2] = {0.0, 0.0};  // default method, reference
  for (int draw = 0; draw < 5; ++draw) {
    std::vector<FitJet> p;
    for (std::size_t i = 0; i < base.size(); ++i) {
      p.push_back(FitJet(base[i] * factor(generator), static_cast<int>(i)));
    }
    const auto h = model.Evaluate(p, omega);
    const auto g = reference.Evaluate(p, omega);
    for (std::size_t k = 0; k < omega.size(); ++k) {
      const Complex<FitJet> expected = TwoMassResponse(p, 0.02, omega[k]);
      const double size = std::hypot(expected.re.a, expected.im.a);
      for (int m = 0; m < 2; ++m) {
        const Complex<FitJet>& got = m == 0 ? h[k] : g[k];
        double error = std::hypot(got.re.a - expected.re.a, got.im.a - expected.im.a) / size;
        for (std::size_t d = 0; d < free.size(); ++d) {
          error = std::max(error, std::hypot(got.re.v[d] - expected.re.v[d],
                                             got.im.v[d] - expected.im.v[d]) *
                                      p[d].a / size);
        }
        worst[m] = std::max(worst[m], error);
        EXPECT_LT(error, kRelativeTolerance)
            << (m == 0 ? "kDirectSolve" : "kJetElimination") << " draw " << draw << " omega "
            << omega[k];
      }
    }
  }
  std::cout << "two-mass closed form: worst relative error (values and d ln H / d ln p) "
            << worst[0] << " (kDirectSolve), " << worst[1] << " (kJetElimination)\n";
}

struct ModelCase {
  std::string file;
  std::string output;
  std::vector<std::string> free;
};

class DirectSolveAgreesWithJetElimination : public ::testing::TestWithParam<ModelCase> {};

TEST_P(DirectSolveAgreesWithJetElimination, ValuesAndDerivativesOverRandomDraws) {
  const ModelCase& c = GetParam();
  const MechanicalNetwork network = MechanicalNetwork::LoadFile(c.file);
  const NetworkFrequencyModel fast(network, c.free, c.output);  // the default: kDirectSolve
  const NetworkFrequencyModel reference(network, c.free, c.output, Eigen::VectorXd(),
                                        EvaluationMethod::kJetElimination);
  const std::vector<double> omega = testing::LogSpacedOmega(0.1, 500.0, 300);
  const std::vector<double> base = fast.BaseFreeValues();
  std::mt19937_64 generator(42);
  std::uniform_real_distribution<double> factor(0.6, 1.4);
  double worst_value = 0.0, worst_derivative = 0.0;
  for (int draw = 0; draw < kNumDraws; ++draw) {
    std::vector<FitJet> p;
    for (std::size_t i = 0; i < base.size(); ++i) {
      p.push_back(FitJet(base[i] * factor(generator), static_cast<int>(i)));
    }
    const auto a = fast.Evaluate(p, omega);
    const auto b = reference.Evaluate(p, omega);
    std::vector<double> values;
    for (const auto& j : p) values.push_back(j.a);
    const auto av = fast.Evaluate(values, omega);
    const auto bv = reference.Evaluate(values, omega);
    ASSERT_EQ(a.size(), omega.size());
    ASSERT_EQ(b.size(), omega.size());
    for (std::size_t k = 0; k < omega.size(); ++k) {
      const double size = std::hypot(b[k].re.a, b[k].im.a);
      const double value_error = std::hypot(a[k].re.a - b[k].re.a, a[k].im.a - b[k].im.a) / size;
      worst_value = std::max(worst_value, value_error);
      EXPECT_LT(value_error, kRelativeTolerance)
          << c.file << " draw " << draw << " omega " << omega[k];
      // The double path: the same numbers as the Jet path's value, and as the reference.
      EXPECT_LT(std::hypot(av[k].re - a[k].re.a, av[k].im - a[k].im.a) / size,
                kSamePathTolerance);
      EXPECT_LT(std::hypot(av[k].re - bv[k].re, av[k].im - bv[k].im) / size, kRelativeTolerance);
      for (std::size_t d = 0; d < base.size(); ++d) {
        // The fit uses d ln H / d ln p = (dH/dp) p / H: compare on that scale.
        const double error =
            std::hypot(a[k].re.v[d] - b[k].re.v[d], a[k].im.v[d] - b[k].im.v[d]) * p[d].a / size;
        worst_derivative = std::max(worst_derivative, error);
        EXPECT_LT(error, kRelativeTolerance)
            << c.file << " d/d" << c.free[d] << " draw " << draw << " omega " << omega[k];
      }
    }
  }
  RecordProperty("worst_value_error", std::to_string(worst_value));
  RecordProperty("worst_derivative_error", std::to_string(worst_derivative));
  std::cout << c.file << ": worst relative value error " << worst_value
            << ", derivative (d ln H / d ln p) " << worst_derivative << "\n";
}

// A robust loss calls the model with one frequency at a time; such calls take the scalar Jet
// elimination (cheaper per point) and must agree with the lane blocks of a whole-sweep call.
TEST_P(DirectSolveAgreesWithJetElimination, OnePointPerCallAgreesWithTheBlockPath) {
  const ModelCase& c = GetParam();
  const NetworkFrequencyModel model(MechanicalNetwork::LoadFile(c.file), c.free, c.output);
  const std::vector<double> omega = testing::LogSpacedOmega(0.1, 500.0, 40);
  std::vector<FitJet> p;
  const std::vector<double> base = model.BaseFreeValues();
  for (std::size_t i = 0; i < base.size(); ++i) {
    p.push_back(FitJet(base[i] * 1.1, static_cast<int>(i)));
  }
  const auto all = model.Evaluate(p, omega);
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const auto one = model.Evaluate(p, std::vector<double>{omega[k]});
    ASSERT_EQ(one.size(), 1u);
    const double size = std::hypot(all[k].re.a, all[k].im.a);
    EXPECT_LT(std::hypot(one[0].re.a - all[k].re.a, one[0].im.a - all[k].im.a) / size,
              kRelativeTolerance);
    for (std::size_t d = 0; d < base.size(); ++d) {
      EXPECT_LT(std::hypot(one[0].re.v[d] - all[k].re.v[d], one[0].im.v[d] - all[k].im.v[d]) *
                    p[d].a / size,
                kRelativeTolerance);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models, DirectSolveAgreesWithJetElimination,
    ::testing::Values(
        ModelCase{testing::IibmProblemFile("model.yaml"), "motor_position_m",
                  {"amplifier_gain", "b_m", "b_f", "L_a", "K_belt", "K_b", "M", "J_m"}},
        ModelCase{testing::IibmProblemFile("model_free_structure.yaml"), "carriage_position_m",
                  {"amplifier_gain", "b_m", "b_f", "L_a", "K_belt", "K_b"}},
        ModelCase{TwoMassFile(), "motor_velocity_rad_s",
                  {"J_m", "M_L", "k_belt", "c_belt", "b_m", "b_L"}}));

}  // namespace
}  // namespace frlq
