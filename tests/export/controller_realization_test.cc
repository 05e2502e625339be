// Modal realisation: same transfer function as the controller it came from (every input), the
// parallel sections and the direct-form polynomials reproduce each input's response, the Schur
// fallback for repeated poles, and quantization moves modal poles less than direct-form ones.
#include <gtest/gtest.h>

#include <complex>
#include <random>

#include "export/controller_realization.h"
#include "export/quantization_analysis.h"

namespace frlq {
namespace {

// Frequency-response agreement of two realisations: rounding of a well-conditioned transform.
constexpr double kResponseTolerance = 1e-10;

std::complex<double> Response(const StateSpace& s, Eigen::Index input, std::complex<double> z) {
  std::complex<double> g = s.D(0, input);
  if (s.num_states() == 0) return g;
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(s.num_states(), s.num_states()) -
                             s.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(s.B.col(input).cast<std::complex<double>>());
  return g + (s.C.cast<std::complex<double>>() * x)(0);
}

std::complex<double> Polynomial(const Eigen::VectorXd& c, std::complex<double> zinv) {
  std::complex<double> v = 0.0, p = 1.0;
  for (Eigen::Index k = 0; k < c.size(); ++k, p *= zinv) v += c[k] * p;
  return v;
}

// A random stable discrete controller with `real` real poles and `pairs` complex pairs near
// z = 1 (the poles of a 1 kHz servo controller), in a random basis.
StateSpace RandomController(std::mt19937_64& rng, int real, int pairs) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g;
  const int n = real + 2 * pairs;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  int i = 0;
  for (; i < real; ++i) A(i, i) = 0.7 + 0.299 * u(rng);
  for (int k = 0; k < pairs; ++k, i += 2) {
    const double r = 0.9 + 0.099 * u(rng), th = 0.2 * u(rng) + 0.001;
    A(i, i) = A(i + 1, i + 1) = r * std::cos(th);
    A(i, i + 1) = r * std::sin(th);
    A(i + 1, i) = -r * std::sin(th);
  }
  Eigen::MatrixXd V(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) V(a, b) = g(rng) + (a == b ? 3.0 : 0.0);
  StateSpace s;
  s.A = V * A * V.inverse();
  s.B = Eigen::MatrixXd(n, 3);
  s.C = Eigen::MatrixXd(1, n);
  s.D = Eigen::MatrixXd(1, 3);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < 3; ++b) s.B(a, b) = g(rng);
    s.C(0, a) = g(rng);
  }
  for (int b = 0; b < 3; ++b) s.D(0, b) = g(rng);
  s.sample_time_s = 1e-3;
  return s;
}

TEST(ModalRealization, SameResponseSectionsAndPolynomialsOnRandomControllers) {
  std::mt19937_64 rng(13);
  for (int draw = 0; draw < 20; ++draw) {
    const int real = draw % 3, pairs = 1 + draw % 2;
    const StateSpace k = RandomController(rng, real, pairs);
    const ControllerRealization r = MakeModalRealization(k, Eigen::VectorXd::Ones(k.num_states()));
    EXPECT_EQ(r.form, "real_modal") << draw;
    // Block structure: nothing outside the sections.
    for (const RealizationSection& s : r.sections) {
      EXPECT_EQ(r.system.A.block(s.offset, 0, s.size, s.offset).norm(), 0.0);
    }
    for (double w : {0.1, 3.0, 50.0, 800.0, 3000.0}) {
      const std::complex<double> z = std::exp(std::complex<double>(0.0, w * 1e-3));
      for (Eigen::Index j = 0; j < 3; ++j) {
        const std::complex<double> g = Response(k, j, z);
        EXPECT_LE(std::abs(Response(r.system, j, z) - g), kResponseTolerance * std::abs(g) + 1e-12) << draw;
        const std::complex<double> zi = 1.0 / z;
        std::complex<double> sum = r.system.D(0, j);
        for (const SectionCoefficients& c : r.section_coefficients) {
          if (c.input != j) continue;
          sum += (c.b0 + c.b1 * zi + c.b2 * zi * zi) / (1.0 + c.a1 * zi + c.a2 * zi * zi);
        }
        EXPECT_LE(std::abs(sum - g), 1e-9 * std::abs(g) + 1e-12) << draw;
        const std::complex<double> direct = Polynomial(r.numerators[j], zi) / Polynomial(r.denominator, zi);
        // The direct form is the ill-conditioned one (poles clustered near z = 1 cancel in
        // the polynomial near w = 0): ~2e-7 relative observed, hence 1e-5 here.
        EXPECT_LE(std::abs(direct - g), 1e-5 * std::abs(g) + 1e-12) << draw;
      }
    }
    // The back-calculation gain transforms with the states: T L_new = L.
    EXPECT_LE((r.T * r.back_calculation_gain - Eigen::VectorXd::Ones(k.num_states())).norm(), 1e-10);
  }
}

TEST(ModalRealization, RepeatedPolesFallBackToSchur) {
  // A Jordan block (defective: no eigenvector basis) in a rotated basis.
  StateSpace k;
  k.A = Eigen::MatrixXd(2, 2);
  k.A << 0.95, 1.0, 0.0, 0.95;
  const Eigen::Matrix2d Q = Eigen::Rotation2Dd(0.3).toRotationMatrix();
  k.A = Q * k.A * Q.transpose();
  k.B = Eigen::MatrixXd::Ones(2, 3);
  k.C = Eigen::MatrixXd::Ones(1, 2);
  k.D = Eigen::MatrixXd::Zero(1, 3);
  k.sample_time_s = 1e-3;
  const ControllerRealization r = MakeModalRealization(k);
  EXPECT_EQ(r.form, "real_schur");
  const std::complex<double> z = std::exp(std::complex<double>(0.0, 0.5));
  EXPECT_LE(std::abs(Response(r.system, 0, z) - Response(k, 0, z)), 1e-10 * std::abs(Response(k, 0, z)));
}

TEST(QuantizationAnalysis, ModalPolesMoveLessThanDirectFormOnes) {
  // Property over clustered poles near z = 1 (three and more states): at 16 bits the direct
  // form moves the poles at least 10x more than the modal form.
  std::mt19937_64 rng(7);
  for (int draw = 0; draw < 10; ++draw) {
    const StateSpace k = RandomController(rng, 1, 1 + draw % 2);
    const ControllerRealization r = MakeModalRealization(k);
    FixedPointOptions o;
    o.state_ranges = Eigen::VectorXd::Constant(k.num_states(), 10.0);
    const FixedPointController q = QuantizeController(r, o);
    const PoleMovement modal = ComparePoles(Poles(r.system), Poles(q.quantized), 1e-3);
    const PoleMovement direct = DirectFormPoleMovement(r, 16);
    // One LSB of the largest A coefficient (~1) at 16 bits is 2^-15 = 3.1e-5.
    EXPECT_LE(modal.max_abs_z, 3.1e-5) << draw;
    EXPECT_GE(direct.max_abs_z, 10.0 * modal.max_abs_z) << draw;
  }
}

}  // namespace
}  // namespace frlq
