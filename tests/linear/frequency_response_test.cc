#include "linear/frequency_response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/input_error.h"

namespace frlq {
namespace {

using Complex = std::complex<double>;

// Analytic first- and fifth-order cases involve only a handful of flops per frequency: the
// response is exact to a few ulps.
constexpr double kAnalyticRelTol = 1e-13;

StateSpace FirstOrderLag(double tau) {
  return MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau),
                        Eigen::MatrixXd::Constant(1, 1, 1.0 / tau),
                        Eigen::MatrixXd::Constant(1, 1, 1.0));
}

TEST(FrequencyResponseTest, FirstOrderLagMagnitudeAndPhase) {
  const double tau = 0.05;
  const Eigen::VectorXd omega = LogSpace(0.1, 1e4, 41);
  const Eigen::VectorXcd h = FrequencyResponse(FirstOrderLag(tau), omega);
  const BodeData bode = Bode(FirstOrderLag(tau), omega);
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const Complex expected = 1.0 / Complex(1.0, omega(k) * tau);
    EXPECT_LT(std::abs(h(k) - expected), kAnalyticRelTol * std::abs(expected)) << omega(k);
    const double wt = omega(k) * tau;
    EXPECT_NEAR(bode.magnitude_db(k), -10.0 * std::log10(1.0 + wt * wt), 1e-11);
    EXPECT_NEAR(bode.phase_deg(k), -std::atan(wt) * 180.0 / std::numbers::pi, 1e-11);
  }
  // The corner: -3.0103 dB and -45 degrees.
  const BodeData corner = Bode(FirstOrderLag(tau), Eigen::VectorXd::Constant(1, 1.0 / tau));
  EXPECT_NEAR(corner.magnitude_db(0), -10.0 * std::log10(2.0), 1e-12);
  EXPECT_NEAR(corner.phase_deg(0), -45.0, 1e-12);
}

// (1/(s+1))^5 as a chain of five lags: the phase is -5 atan(w), reaching -450 degrees, so it
// must be unwrapped across the -180 degree branch cut of arg().
TEST(FrequencyResponseTest, BodePhaseIsUnwrappedBeyondMinus180) {
  StateSpace lag = FirstOrderLag(1.0);
  StateSpace chain = lag;
  for (int i = 0; i < 4; ++i) chain = Series(chain, lag);
  const Eigen::VectorXd omega = LogSpace(1e-2, 1e3, 200);
  const BodeData bode = Bode(chain, omega);
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    EXPECT_NEAR(bode.phase_deg(k), -5.0 * std::atan(omega(k)) * 180.0 / std::numbers::pi, 1e-9);
    EXPECT_NEAR(bode.magnitude_db(k), -50.0 * std::log10(1.0 + omega(k) * omega(k)), 1e-9);
  }
  EXPECT_LT(bode.phase_deg(omega.size() - 1), -440.0);
}

// Discrete lag x[k+1] = a x[k] + (1-a) u[k], y = x: H(z) = (1-a)/(z-a) at z = e^{j w T}.
TEST(FrequencyResponseTest, DiscreteSystemUsesUnitCircle) {
  const double a = 0.9, T = 1e-3;
  StateSpace d =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, 1.0 - a),
                     Eigen::MatrixXd::Constant(1, 1, 1.0));
  d.sample_time_s = T;
  const Eigen::VectorXd omega = LogSpace(1.0, 3000.0, 30);  // up to just below Nyquist
  const Eigen::VectorXcd h = FrequencyResponse(d, omega);
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const Complex z = std::polar(1.0, omega(k) * T);
    const Complex expected = (1.0 - a) / (z - a);
    EXPECT_LT(std::abs(h(k) - expected), kAnalyticRelTol * std::abs(expected));
  }
}

// A random dense MIMO system: the Hessenberg path must agree with a direct dense solve (both
// are backward stable here because the matrix is well scaled), entry by entry of the full
// response matrix, and the single-entry overload must agree with the matrix overload.
TEST(FrequencyResponseTest, MimoAgreesWithDenseSolveForWellScaledSystem) {
  std::srand(7);
  const int n = 9, m = 2, p = 3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n) - 3.0 * Eigen::MatrixXd::Identity(n, n);
  const StateSpace s = MakeStateSpace(A, Eigen::MatrixXd::Random(n, m),
                                      Eigen::MatrixXd::Random(p, n), Eigen::MatrixXd::Random(p, m));
  const FrequencyResponseEvaluator evaluator(s);
  const Eigen::VectorXd omega = LogSpace(0.01, 100.0, 15);
  // Condition numbers of (jwI - A) here are below 1e3: agreement to 1e-12 is ample.
  constexpr double kWellScaledRelTol = 1e-12;
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const Eigen::MatrixXcd M =
        Complex(0.0, omega(k)) * Eigen::MatrixXcd::Identity(n, n) - A.cast<Complex>();
    const Eigen::MatrixXcd dense =
        s.C.cast<Complex>() * M.partialPivLu().solve(s.B.cast<Complex>()) + s.D.cast<Complex>();
    const Eigen::MatrixXcd G = evaluator.Evaluate(omega(k));
    EXPECT_LT((G - dense).norm(), kWellScaledRelTol * dense.norm());
    for (Eigen::Index i = 0; i < p; ++i) {
      for (Eigen::Index j = 0; j < m; ++j) {
        const Eigen::VectorXcd single =
            evaluator.Evaluate(Eigen::VectorXd::Constant(1, omega(k)), i, j);
        EXPECT_LT(std::abs(single(0) - G(i, j)), kWellScaledRelTol * dense.norm());
      }
    }
  }
  EXPECT_THROW(evaluator.Evaluate(omega, 3, 0), ContractError);
  EXPECT_THROW(evaluator.Evaluate(omega, 0, 2), ContractError);
}

// At an exact pole on the contour the response is reported as non-finite, not as an error and not
// as a large finite number.
TEST(FrequencyResponseTest, ResponseAtAPoleIsNonFinite) {
  const StateSpace double_integrator = MakeStateSpace(
      (Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(), (Eigen::MatrixXd(2, 1) << 0, 1).finished(),
      (Eigen::MatrixXd(1, 2) << 1, 0).finished());
  const Eigen::VectorXcd h = FrequencyResponse(double_integrator, Eigen::Vector2d(0.0, 2.0));
  EXPECT_FALSE(std::isfinite(std::abs(h(0))));
  EXPECT_NEAR(h(1).real(), -0.25, 1e-15);  // 1/(j2)^2
  EXPECT_NEAR(h(1).imag(), 0.0, 1e-15);
}

TEST(FrequencyResponseTest, StaticGainOnlySystem) {
  StateSpace s;
  s.A.resize(0, 0);
  s.B.resize(0, 1);
  s.C.resize(1, 0);
  s.D = Eigen::MatrixXd::Constant(1, 1, 2.5);
  const Eigen::VectorXcd h = FrequencyResponse(s, LogSpace(1.0, 10.0, 3));
  EXPECT_EQ(h(1), Complex(2.5, 0.0));
}

struct ChainReference {
  Eigen::MatrixXd A, B, C;
  Eigen::VectorXd omega;
  Eigen::VectorXcd response;
};

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j) {
  Eigen::MatrixXd M(j.size(), j[0].size());
  for (std::size_t r = 0; r < j.size(); ++r) {
    for (std::size_t c = 0; c < j[r].size(); ++c) M(r, c) = j[r][c].get<double>();
  }
  return M;
}

ChainReference LoadChainReference(const std::string& file = "stiff_chain_response.json") {
  std::ifstream in(std::string(FRLQ_SOURCE_DIR) + "/tests/data/linear/" + file);
  EXPECT_TRUE(in.good()) << "missing tests/data/linear/" << file;
  const nlohmann::json j = nlohmann::json::parse(in);
  ChainReference ref;
  ref.A = MatrixFromJson(j["A"]);
  ref.B = MatrixFromJson(j["B"]);
  ref.C = MatrixFromJson(j["C"]);
  const auto& w = j["omega_rad_s"];
  ref.omega.resize(w.size());
  ref.response.resize(w.size());
  for (std::size_t k = 0; k < w.size(); ++k) {
    ref.omega(k) = w[k].get<double>();
    ref.response(k) =
        Complex(j["response_real"][k].get<double>(), j["response_imag"][k].get<double>());
  }
  return ref;
}

// The stiff, badly scaled chain (masses 1e-4..1e2 kg, springs 1e3..1e10 N/m, output in um; A
// entries span 1e-2..1e14, the response spans 1e5..1e-23) against the exact rational-arithmetic
// response of scripts/make_linear_reference.py, over 0.1..1e8 rad/s (37 points through all
// resonances). The naive dense LU of (j w I - A) is evaluated alongside for comparison. Without
// the iterative refinement the Hessenberg path measured relative errors up to 2.8 at 1e8 rad/s
// and 3e-5 near the first resonance, so this test guards the refinement.
TEST(FrequencyResponseTest, StiffBadlyScaledChainMatchesExactReference) {
  const ChainReference ref = LoadChainReference();
  ASSERT_EQ(ref.A.rows(), 8);
  const StateSpace s = MakeStateSpace(ref.A, ref.B, ref.C);
  const Eigen::VectorXcd h = FrequencyResponse(s, ref.omega);
  const Eigen::VectorXcd poles = Poles(s);
  // Away from resonances the refined Hessenberg solve is accurate to ~1e-9 (worst measured
  // 3e-9 at 1.8 rad/s, limited by the 1e8 : 3 spread of the time constants); 1e-8 leaves a
  // factor 3 of margin.
  constexpr double kStiffRelTol = 1e-8;
  // Within 2 % of a resonance of damping ratio 1.6e-6 the response's relative condition number
  // is ~1e9 (both this method and the naive solve measure 1e-7 at 3.162 rad/s, 0.5 % from the
  // 3.146 rad/s mode): the exact answer for the rounded matrix cannot be approached closer.
  constexpr double kNearResonanceRelTol = 1e-6;
  double worst_ours = 0.0, worst_naive = 0.0;
  const Eigen::Index n = ref.A.rows();
  for (Eigen::Index k = 0; k < ref.omega.size(); ++k) {
    const double w = ref.omega(k);
    const double rel = std::abs(h(k) - ref.response(k)) / std::abs(ref.response(k));
    double nearest_pole = 1e300;
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      nearest_pole = std::min(nearest_pole, std::abs(Complex(0.0, w) - poles(i)));
    }
    const bool near_resonance = nearest_pole < 0.02 * w;
    EXPECT_LT(rel, near_resonance ? kNearResonanceRelTol : kStiffRelTol) << "omega = " << w;
    worst_ours = std::max(worst_ours, rel);
    // Naive: dense LU of (j w I - A) on the unbalanced matrix.
    const Eigen::MatrixXcd M =
        Complex(0.0, w) * Eigen::MatrixXcd::Identity(n, n) - ref.A.cast<Complex>();
    const Complex naive =
        (ref.C.cast<Complex>() * M.partialPivLu().solve(ref.B.cast<Complex>()))(0, 0);
    worst_naive =
        std::max(worst_naive, std::abs(naive - ref.response(k)) / std::abs(ref.response(k)));
  }
  std::cout << "stiff chain worst relative error: balanced Hessenberg + refinement " << worst_ours
            << ", naive dense LU " << worst_naive << "\n";
  RecordProperty("worst_relative_error_hessenberg", std::to_string(worst_ours));
  RecordProperty("worst_relative_error_naive_dense", std::to_string(worst_naive));
}

// The IIBM axis-1 13-state model (frozen from frlq::model, entries 5e-6..5e9, a rigid-body
// integrator), command -> carriage position, 0.1..1e5 rad/s, against its exact response.
TEST(FrequencyResponseTest, Iibm13StateModelMatchesExactReference) {
  const ChainReference ref = LoadChainReference("iibm_axis1_response.json");
  ASSERT_EQ(ref.A.rows(), 13);
  const Eigen::VectorXcd h = FrequencyResponse(MakeStateSpace(ref.A, ref.B, ref.C), ref.omega);
  // Measured worst 4.3e-11 (low frequency, where the slow friction pole and the 5e9 stiffness
  // entries meet); 1e-9 leaves an order of magnitude of margin.
  constexpr double kIibmRelTol = 1e-9;
  const Eigen::Index n = ref.A.rows();
  double worst_ours = 0.0, worst_naive = 0.0;
  for (Eigen::Index k = 0; k < ref.omega.size(); ++k) {
    const double rel = std::abs(h(k) - ref.response(k)) / std::abs(ref.response(k));
    EXPECT_LT(rel, kIibmRelTol) << "omega = " << ref.omega(k);
    worst_ours = std::max(worst_ours, rel);
    const Eigen::MatrixXcd M =
        Complex(0.0, ref.omega(k)) * Eigen::MatrixXcd::Identity(n, n) - ref.A.cast<Complex>();
    const Complex naive =
        (ref.C.cast<Complex>() * M.partialPivLu().solve(ref.B.cast<Complex>()))(0, 0);
    worst_naive =
        std::max(worst_naive, std::abs(naive - ref.response(k)) / std::abs(ref.response(k)));
  }
  std::cout << "IIBM 13-state worst relative error: balanced Hessenberg + refinement " << worst_ours
            << ", naive dense LU " << worst_naive << "\n";
  RecordProperty("worst_relative_error_hessenberg", std::to_string(worst_ours));
  RecordProperty("worst_relative_error_naive_dense", std::to_string(worst_naive));
}

// A dense, badly scaled system with exactly known poles and response: A = S T L T^{-1} S^{-1},
// with L block diagonal (poles -1 +- 3j, -10, -50 +- 1000j, -2e4, -500 +- 3e5j, -1e6), T unit
// lower bidiagonal (integer inverse) and S = diag(2^e), e from -20 to 33. Every product is exact
// in floating point, so the stored A has exactly these poles and the response is exactly the
// modal sum sum_blocks c_k (sI - L_k)^{-1} b_k, evaluated here in complex arithmetic.
TEST(FrequencyResponseTest, BadlyScaledSimilarityMatchesModalSum) {
  const int n = 10;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  auto pair = [&L](int i, double sigma, double omega) {
    L(i, i) = sigma;
    L(i + 1, i + 1) = sigma;
    L(i, i + 1) = omega;
    L(i + 1, i) = -omega;
  };
  pair(0, -1.0, 3.0);
  L(2, 2) = -10.0;
  pair(3, -50.0, 1000.0);
  L(5, 5) = -2e4;
  pair(6, -500.0, 3e5);
  L(8, 8) = -1e6;
  L(9, 9) = -3.0;
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Tinv = Eigen::MatrixXd::Identity(n, n);
  for (int i = 1; i < n; ++i) T(i, i - 1) = 1.0;  // (I + N)^{-1} = sum_k (-N)^k
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) Tinv(i, j) = ((i - j) % 2 == 0) ? 1.0 : -1.0;
  }
  ASSERT_TRUE((T * Tinv).isIdentity(0.0));
  const int exponents[n] = {-20, 33, 0, 12, -7, 25, 3, -15, 30, 8};
  Eigen::VectorXd S(n);
  for (int i = 0; i < n; ++i) S(i) = std::ldexp(1.0, exponents[i]);
  Eigen::VectorXd b_modal(n), c_modal(n);
  b_modal << 1, 2, 1, 3, 1, 1, 2, 1, 1, 1;
  c_modal << 2, 1, 1, 1, 2, 1, 1, 1, 1, 1;
  const Eigen::MatrixXd A = S.asDiagonal() * (T * L * Tinv) * S.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd B = S.asDiagonal() * (T * b_modal);
  const Eigen::MatrixXd C = c_modal.transpose() * Tinv * S.cwiseInverse().asDiagonal();
  const StateSpace s = MakeStateSpace(A, B, C);
  std::cout << "badly scaled similarity: |A| entries from "
            << A.cwiseAbs().unaryExpr([](double v) { return v == 0 ? 1e300 : v; }).minCoeff()
            << " to " << A.cwiseAbs().maxCoeff() << "\n";

  auto modal = [&](Complex z, double* scale) {
    Complex sum = 0.0;
    *scale = 0.0;
    auto add = [&](Complex term) {
      sum += term;
      *scale += std::abs(term);
    };
    for (int i : {0, 3, 6}) {  // 2x2 blocks [sigma w; -w sigma]
      const Complex a = z - L(i, i);
      const double w = L(i, i + 1);
      const Complex det = a * a + w * w;
      const Complex x0 = (a * b_modal(i) + w * b_modal(i + 1)) / det;
      const Complex x1 = (-w * b_modal(i) + a * b_modal(i + 1)) / det;
      add(c_modal(i) * x0);
      add(c_modal(i + 1) * x1);
    }
    for (int i : {2, 5, 8, 9}) add(c_modal(i) * b_modal(i) / (z - L(i, i)));
    return sum;
  };
  const Eigen::VectorXd omega = LogSpace(1e-2, 1e8, 61);
  const Eigen::VectorXcd h = FrequencyResponse(s, omega);
  // Error relative to the modal scale sum |terms|. Measured worst: 3.3e-11 for this method (the
  // eigenvector basis T S has condition ~1e16 before balancing, ~1e3 after), 1.8e-12 for the
  // naive dense LU (partial pivoting is nearly insensitive to a diagonal similarity); the
  // tolerance is 3x the measured worst of this method.
  constexpr double kModalRelTol = 1e-10;
  double worst_ours = 0.0, worst_naive = 0.0;
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    double scale = 0.0;
    const Complex exact = modal(Complex(0.0, omega(k)), &scale);
    const double rel = std::abs(h(k) - exact) / scale;
    EXPECT_LT(rel, kModalRelTol) << "omega = " << omega(k);
    worst_ours = std::max(worst_ours, rel);
    const Eigen::MatrixXcd M =
        Complex(0.0, omega(k)) * Eigen::MatrixXcd::Identity(n, n) - A.cast<Complex>();
    const Complex naive = (C.cast<Complex>() * M.partialPivLu().solve(B.cast<Complex>()))(0, 0);
    worst_naive = std::max(worst_naive, std::abs(naive - exact) / scale);
  }
  std::cout << "badly scaled similarity worst relative error: balanced Hessenberg + refinement "
            << worst_ours << ", naive dense LU " << worst_naive << "\n";
  RecordProperty("worst_relative_error_hessenberg", std::to_string(worst_ours));
  RecordProperty("worst_relative_error_naive_dense", std::to_string(worst_naive));
}

TEST(FrequencyResponseTest, LogSpaceEndpointsAndConstantRatio) {
  const Eigen::VectorXd w = LogSpace(0.1, 1000.0, 5);
  ASSERT_EQ(w.size(), 5);
  EXPECT_EQ(w(0), 0.1);
  EXPECT_EQ(w(4), 1000.0);
  for (int i = 1; i < 5; ++i) EXPECT_NEAR(w(i) / w(i - 1), 10.0, 1e-12);
  EXPECT_EQ(LogSpace(3.0, 4.0, 1)(0), 3.0);
  EXPECT_THROW(LogSpace(0.0, 1.0, 3), ContractError);
  EXPECT_THROW(LogSpace(1.0, 10.0, 0), ContractError);
}

}  // namespace
}  // namespace frlq
