// Benchmark collections for the CARE and DARE solvers (src/control/riccati.h) against references
// computed in extended precision (mpmath, 60 digits; generator and provenance in
// tests/data/riccati/make_reference.py and README.md):
//   carex_mp.json          CAREX (Abels & Benner 1999, SLICOT BB01AD) at default and extreme
//                          parameter values
//   chains_mp.json         stiff, lightly damped spring-mass-damper chains with a motor lag,
//                          n = 13..31, load weights 1e-2..1e10
//   wide_spectrum_mp.json  Q (and R) with eigenvalues over 12 decades (CARE)
//   darex_mp.json          DAREX (Abels & Benner 1999, SLICOT BB02AD)
//   wide_spectrum_dare_mp.json  the same spectra for the DARE
//   refusals.json          no stabilizing solution (cause known by construction) and DAREX cases
//                          outside the R > 0 contract
// Every solution returned must have relative K error <= 1e-8 against the reference; cases not
// yet solved must be refused explicitly (numerical status, see CheckCollection); the worst error
// per collection and every refusal with its reason are printed. minimum_solved records the
// solved count when the test was written (a floor against regressions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "control/riccati.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;

// Cases with a stabilizing solution that the solver refuses claiming a property of the problem:
// none any more (kept so a regression names the case).
// CAREX 2.8 at eps = 1e-8 (formerly "not stabilizable": the pair 1e-8 +- i is controllable with
// sigma_min[A - lambda I, B] = 1.4e-8, at the PBH tolerance; then refused as numerically
// undecidable in double) is now solved by the certified long double solve, see
// CarexNearUncontrollableIsSolvedAndCertifiedInLongDouble. CAREX 2.6 at eps = 1e8 (Q with
// eigenvalues 1e-8, 1, 1e8; the mode is seen at 1.5e-16 of ||Q||, rounding level of double) is
// solved, the undetectability verdict being confirmed in long double before a refusal (K error
// 8.6e-11). DAREX 2.5 at tau = 1e12 (A(1,1) = 1 - 1e-12, B(1) = 1e-12, closed-loop pole 2.2e-12
// inside the unit circle; formerly "not detectable") is solved by the near-axis retry with the
// extended stage (K error 2.1e-11): the DARE residual is evaluated in the E = A - I form, which
// A'XA - X with X(1,1) = 3e11 was not accurate enough for even in long double (K error 2e-8).
const std::set<std::string> kKnownFalseClaims = {};

// The issue's accuracy requirement on the gain, relative Frobenius norm.
constexpr double kGainTolerance = 1e-8;
// The norm-based gain error estimate must not be beaten by more than this factor (it is an
// estimate, not a rigorous bound: measured at most 11 under GCC 12 -O3 and 32 under clang 14
// -O1, the sanitizer build, both on the wide-spectrum CARE cases solved by the extended stage;
// the first-order gain_error_estimate alone was beaten by up to 1e7 on CAREX and 1.7e6 on the
// chains).
constexpr double kGainNormEstimateFactor = 100.0;
// The reference itself is exact to ~1e-30 and then rounded to double: 1e-16 relative.
// Symmetry: the solver symmetrizes, so X = X' to rounding.
constexpr double kSymmetryTolerance = 1e-14;

MatrixXd Mat(const nlohmann::json& rows) {
  const Eigen::Index r = static_cast<Eigen::Index>(rows.size());
  const Eigen::Index c = r == 0 ? 0 : static_cast<Eigen::Index>(rows[0].size());
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) M(i, j) = rows[i][j].get<double>();
  return M;
}

nlohmann::json Load(const std::string& file) {
  const std::string path = std::string(FRLQ_SOURCE_DIR) + "/tests/data/riccati/" + file;
  std::ifstream in(path);
  if (!in.good()) {
    ADD_FAILURE() << "cannot open " << path;
    return nlohmann::json::object({{"cases", nlohmann::json::array()}});
  }
  return nlohmann::json::parse(in);
}

bool IsIndefinite(const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N) {
  const MatrixXd Qr = Q - N * R.llt().solve(N.transpose());
  Eigen::SelfAdjointEigenSolver<MatrixXd> eigen(0.5 * (Qr + Qr.transpose()));
  return eigen.eigenvalues().minCoeff() < -1e-10 * std::max(1.0, Qr.norm());
}

struct Outcome {
  RiccatiStatus status = RiccatiStatus::kInvalidInput;
  std::string message;
  RiccatiSolution solution;
};

Outcome Solve(bool discrete, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
              const MatrixXd& R, const MatrixXd& N, const RiccatiOptions& options) {
  Outcome out;
  if (discrete) {
    DiscreteRiccatiSolver solver(options);
    solver.compute(A, B, Q, R, N);
    out.status = solver.info();
    out.message = solver.message();
    if (out.status == RiccatiStatus::kSuccess) out.solution = solver.solution();
  } else {
    ContinuousRiccatiSolver solver(options);
    solver.compute(A, B, Q, R, N);
    out.status = solver.info();
    out.message = solver.message();
    if (out.status == RiccatiStatus::kSuccess) out.solution = solver.solution();
  }
  return out;
}

// The certified near-axis solve (riccati.cc, CertifiedExtendedSolve) returns loops stable by less
// than double precision resolves; their stability is checked here in long double.
constexpr const char* kCertifiedMethod = "long-double-schur-near-axis";

// Properties every returned solution has: X symmetric, K consistent with X, closed loop stable.
void ExpectProperties(bool discrete, const RiccatiSolution& s, const MatrixXd& A,
                      const MatrixXd& B) {
  EXPECT_LE((s.X - s.X.transpose()).norm(), kSymmetryTolerance * std::max(1.0, s.X.norm()));
  if (s.method == kCertifiedMethod) {
    using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    const LongMatrix Ac = A.cast<long double>() - B.cast<long double>() * s.K.cast<long double>();
    Eigen::ComplexEigenSolver<LongMatrix> cl(Ac, /*computeEigenvectors=*/false);
    ASSERT_EQ(cl.info(), Eigen::Success);
    if (discrete) {
      EXPECT_LT(cl.eigenvalues().cwiseAbs().maxCoeff(), 1.0L);
    } else {
      EXPECT_LT(cl.eigenvalues().real().maxCoeff(), 0.0L);
    }
  } else {
    Eigen::EigenSolver<MatrixXd> cl(A - B * s.K, /*computeEigenvectors=*/false);
    if (discrete) {
      EXPECT_LT(cl.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
    } else {
      EXPECT_LT(cl.eigenvalues().real().maxCoeff(), 0.0);
    }
  }
  EXPECT_GE(s.condition_estimate, 1.0);
  // The estimates are sizes of the next Newton correction: exactly 0 when the residual rounds to
  // 0 (DAREX 2.3, closed-form-like data), never negative or NaN.
  EXPECT_GE(s.forward_error_estimate, 0.0);
  EXPECT_GE(s.gain_error_estimate, 0.0);
  EXPECT_GE(s.gain_error_norm_estimate, s.gain_error_estimate);
}

// Solves every case of a collection, checks K against the reference and prints a summary.
void CheckCollection(const std::string& file, bool discrete, int minimum_solved) {
  const nlohmann::json data = Load(file);
  double worst = 0.0, worst_x = 0.0, worst_estimate_ratio = 0.0, worst_gain_ratio = 0.0,
         worst_gain_norm_ratio = 0.0;
  std::string worst_name;
  int solved = 0;
  std::vector<std::string> refused;
  for (const auto& c : data["cases"]) {
    const std::string name = c["name"].get<std::string>();
    SCOPED_TRACE(name);
    const MatrixXd A = Mat(c["A"]), B = Mat(c["B"]), Q = Mat(c["Q"]), R = Mat(c["R"]),
                   N = Mat(c["N"]), X_ref = Mat(c["X"]), K_ref = Mat(c["K"]);
    RiccatiOptions options;
    const bool indefinite = IsIndefinite(Q, R, N);
    if (indefinite) {
      // General (non-LQ) equation: refused by default as invalid input, solved on request.
      const Outcome lq = Solve(discrete, A, B, Q, R, N, options);
      EXPECT_EQ(lq.status, RiccatiStatus::kInvalidInput) << lq.message;
      EXPECT_NE(lq.message.find("not positive semidefinite"), std::string::npos) << lq.message;
      options.allow_indefinite_q = true;
    }
    const Outcome out = Solve(discrete, A, B, Q, R, N, options);
    if (out.status != RiccatiStatus::kSuccess) {
      // Not yet solved (issue 12 is open for these, listed in the output): the refusal must be
      // explicit and, since the reference proves a stabilizing solution exists, must not claim
      // a property of the problem -- except the known false claims at extreme parameters
      // (numerically indistinguishable from the claimed property, see kKnownFalseClaims).
      EXPECT_FALSE(out.message.empty());
      if (out.status == RiccatiStatus::kNoStabilizingSolution) {
        EXPECT_TRUE(kKnownFalseClaims.count(name) == 1) << "false claim: " << out.message;
      } else {
        EXPECT_TRUE(out.status == RiccatiStatus::kIllConditioned ||
                    out.status == RiccatiStatus::kNotConverged)
            << ToString(out.status) << ": " << out.message;
      }
      refused.push_back(name + " [" + ToString(out.status) + "] " + out.message);
      continue;
    }
    ++solved;
    const RiccatiSolution& s = out.solution;
    const double k_error = (s.K - K_ref).norm() / std::max(K_ref.norm(), 1e-300);
    const double x_error = (s.X - X_ref).norm() / std::max(X_ref.norm(), 1e-300);
    // K = 0 exactly (DAREX 4.1): compare absolutely against the scale of X.
    const double k_check = K_ref.norm() == 0.0 ? s.K.norm() / std::max(1.0, X_ref.norm())
                                               : k_error;
    EXPECT_LE(k_check, kGainTolerance) << "K error " << k_check << ", X error " << x_error;
    ExpectProperties(discrete, s, A, B);
    if (k_check > worst) {
      worst = k_check;
      worst_name = name;
    }
    worst_x = std::max(worst_x, x_error);
    // The estimate should bound the actual error within a modest factor (first-order bound).
    if (s.forward_error_estimate > 0.0) {
      worst_estimate_ratio = std::max(worst_estimate_ratio, x_error / s.forward_error_estimate);
    }
    // The range [gain_error_estimate, gain_error_norm_estimate] should hold the actual error
    // (within kGainNormEstimateFactor above; K = 0 exactly is measured on another scale).
    if (K_ref.norm() > 0.0) {
      EXPECT_LE(k_check, kGainNormEstimateFactor * s.gain_error_norm_estimate + 1e-300)
          << "K error " << k_check << ", norm-based estimate " << s.gain_error_norm_estimate;
      if (s.gain_error_estimate > 0.0) {
        worst_gain_ratio = std::max(worst_gain_ratio, k_check / s.gain_error_estimate);
      }
      if (s.gain_error_norm_estimate > 0.0) {
        worst_gain_norm_ratio =
            std::max(worst_gain_norm_ratio, k_check / s.gain_error_norm_estimate);
      }
    }
    std::printf("  %-26s n=%3d  K err %.1e (est %.1e, norm est %.1e)  X err %.1e (est %.1e)  "
                "cond %.1e  steps %d  %s%s\n",
                name.c_str(), static_cast<int>(A.rows()), k_check, s.gain_error_estimate,
                s.gain_error_norm_estimate, x_error,
                s.forward_error_estimate, s.condition_estimate, s.refinement_steps,
                s.method.c_str(), indefinite ? "  (allow_indefinite_q)" : "");
  }
  std::printf("[%s] %s: %d/%d solved, worst relative K error %.2e (%s), worst X error %.2e, "
              "worst (X error / forward error estimate) %.2g, worst (K error / gain error "
              "estimate) %.2g, worst (K error / norm-based gain error estimate) %.2g\n",
              discrete ? "DARE" : "CARE", file.c_str(), solved,
              static_cast<int>(data["cases"].size()), worst, worst_name.c_str(), worst_x,
              worst_estimate_ratio, worst_gain_ratio, worst_gain_norm_ratio);
  for (const std::string& r : refused) std::printf("  REFUSED %s\n", r.c_str());
  EXPECT_GE(solved, minimum_solved) << "regression: fewer cases solved than when recorded";
}

// The extended-precision stage is what solves the CARE cases with condition ~1e20 and the
// DAREX cases with condition ~1e8 at extreme parameters: without it each is refused (explicit
// numerical status), with it each is returned with the "-extended" method and K within the
// issue's tolerance of the 60-digit reference.
TEST(RiccatiCollections, ExtendedPrecisionStageSolvesTheNumericalRefusals) {
  const std::vector<std::pair<std::string, std::set<std::string>>> wanted = {
      {"wide_spectrum_mp.json", {"wide5_n5_m1", "wide7_n6_m1"}},
      {"darex_mp.json", {"darex2.1_1e+12", "darex2.5_1e+08"}}};
  int checked = 0;
  for (const auto& [file, names] : wanted) {
    const bool discrete = file == "darex_mp.json";
    const nlohmann::json data = Load(file);
    for (const auto& c : data["cases"]) {
      const std::string name = c["name"].get<std::string>();
      if (names.count(name) == 0) continue;
      SCOPED_TRACE(name);
      ++checked;
      const MatrixXd A = Mat(c["A"]), B = Mat(c["B"]), Q = Mat(c["Q"]), R = Mat(c["R"]),
                     N = Mat(c["N"]), K_ref = Mat(c["K"]);
      RiccatiOptions double_only;
      double_only.extended_precision_refinement = false;
      const Outcome plain = Solve(discrete, A, B, Q, R, N, double_only);
      // Without the stage the double result is refused or, when the double stage lands just
      // under the refusal threshold (compiler-dependent: DAREX 2.1 at 1e12 under clang -O1), it
      // misses the issue's K accuracy: either way the stage is what makes the case pass.
      const bool refused = plain.status == RiccatiStatus::kNotConverged ||
                           plain.status == RiccatiStatus::kIllConditioned;
      const bool inaccurate = plain.status == RiccatiStatus::kSuccess &&
                              (plain.solution.K - K_ref).norm() / K_ref.norm() > kGainTolerance;
      EXPECT_TRUE(refused || inaccurate) << ToString(plain.status) << ": " << plain.message;
      const Outcome extended = Solve(discrete, A, B, Q, R, N, RiccatiOptions{});
      ASSERT_EQ(extended.status, RiccatiStatus::kSuccess) << extended.message;
      EXPECT_NE(extended.solution.method.find("-extended"), std::string::npos);
      EXPECT_LE((extended.solution.K - K_ref).norm() / K_ref.norm(), kGainTolerance);
      ExpectProperties(discrete, extended.solution, A, B);
    }
  }
  EXPECT_EQ(checked, 4);
}

// CAREX 2.8 at eps = 1e-8 has a stabilizing solution (60-digit reference) whose optimal loop is
// stable by 5e-17: the stable Hamiltonian eigenvalues are -5.0000000000000005842e-17 +- i
// (mpmath 1.3.0, 60 digits, eig of the Hamiltonian; = -eps^2 / 2). Double precision cannot resolve
// that margin, so every double path refuses it as "numerically undecidable"; the certified long
// double solve computes and certifies it. Checked: success with the certified method, K within
// kGainTolerance of the reference, closed-loop poles at the reference to kPoleMarginResolution of
// the margin, and, without the near-axis solve, the old numerical refusal (never "not
// stabilizable").
// The certified poles must resolve the 5e-17 margin to this fraction (the long double eigenvalue
// error measured with mpmath at 64 bits is ~2e-20, 4e-4 of the margin).
constexpr double kPoleMarginResolution = 0.1;
TEST(RiccatiCollections, CarexNearUncontrollableIsSolvedAndCertifiedInLongDouble) {
  const nlohmann::json data = Load("carex_mp.json");
  int checked = 0;
  for (const auto& c : data["cases"]) {
    if (c["name"].get<std::string>() != "carex2.8_eps1e-08") continue;
    ++checked;
    const MatrixXd A = Mat(c["A"]), B = Mat(c["B"]), Q = Mat(c["Q"]), R = Mat(c["R"]),
                   N = Mat(c["N"]), K_ref = Mat(c["K"]);
    const Outcome out = Solve(false, A, B, Q, R, N, {});
    ASSERT_EQ(out.status, RiccatiStatus::kSuccess) << out.message;
    EXPECT_EQ(out.solution.method, kCertifiedMethod);
    const double k_error = (out.solution.K - K_ref).norm() / K_ref.norm();
    EXPECT_LE(k_error, kGainTolerance);
    EXPECT_LE(k_error, kGainNormEstimateFactor * out.solution.gain_error_norm_estimate);
    ExpectProperties(false, out.solution, A, B);
    constexpr double kReferenceMargin = -5.0000000000000005842e-17;
    int near_axis = 0;
    std::complex<double> near_axis_pole;
    for (Eigen::Index i = 0; i < out.solution.closed_loop_poles.size(); ++i) {
      const std::complex<double> pole = out.solution.closed_loop_poles(i);
      if (std::abs(std::abs(pole.imag()) - 1.0) > 1e-6) continue;
      ++near_axis;
      near_axis_pole = pole;
      EXPECT_LT(pole.real(), 0.0);
      EXPECT_NEAR(pole.real(), kReferenceMargin, kPoleMarginResolution * -kReferenceMargin);
    }
    EXPECT_EQ(near_axis, 2);
    std::printf("  carex2.8_eps1e-08 -> [%s] %s: K err %.1e (est %.1e), poles %.4e +- %.4fi\n",
                ToString(out.status), out.solution.method.c_str(), k_error,
                out.solution.gain_error_estimate, near_axis_pole.real(),
                std::abs(near_axis_pole.imag()));

    RiccatiOptions no_near_axis;
    no_near_axis.resolve_near_axis = false;
    const Outcome refused = Solve(false, A, B, Q, R, N, no_near_axis);
    EXPECT_EQ(refused.status, RiccatiStatus::kIllConditioned) << refused.message;
    EXPECT_NE(refused.message.find("numerically undecidable at double precision"),
              std::string::npos)
        << refused.message;
    EXPECT_NE(refused.message.find("in long double sigma_min = 1.41e-08"), std::string::npos)
        << refused.message;
    EXPECT_EQ(refused.message.find("not stabilizable"), std::string::npos) << refused.message;
  }
  EXPECT_EQ(checked, 1);
}

// Beyond long double: CAREX 2.8 at eps = 3e-9, 1e-9 and 1e-10 still has a stabilizing solution,
// but its margin is eps^2 / 2 = 4.5e-18, 5e-19 and 5e-21 (mpmath 1.3.0, 60 digits), below the
// certification bound (~2e-17) and down to below the long double rounding level (eps_long
// 1.1e-19). No precision the solver has can certify such a gain, so it must be refused as a
// numerical failure that names the certification, never as a property of the problem. At
// eps = 1e-10 the PBH distance 1.4e-10 was below the sqrt-based long double PBH tolerance
// (6.6e-10) and the refusal said "not stabilizable"; the mode is well conditioned (A is normal,
// kappa = 1), so the data-rounding threshold (riccati.cc, kPbhRoundingFactor) now applies.
TEST(RiccatiCollections, CarexMarginBelowLongDoubleIsRefusedNumerically) {
  for (const double eps : {3e-9, 1e-9, 1e-10}) {
    SCOPED_TRACE(eps);
    MatrixXd A(4, 4);
    A << -eps, 1, 0, 0, -1, -eps, 0, 0, 0, 0, eps, 1, 0, 0, -1, eps;
    const MatrixXd B = MatrixXd::Ones(4, 1), Q = MatrixXd::Ones(4, 4), R = MatrixXd::Ones(1, 1);
    const Outcome out = Solve(false, A, B, Q, R, MatrixXd(), {});
    EXPECT_EQ(out.status, RiccatiStatus::kIllConditioned) << out.message;
    EXPECT_NE(out.message.find("certified long double solve"), std::string::npos) << out.message;
    EXPECT_EQ(out.message.find("not stabilizable"), std::string::npos) << out.message;
    std::printf("  carex2.8 eps=%g -> [%s] %s\n", eps, ToString(out.status), out.message.c_str());
  }
}

// Property over random near-uncontrollable problems of the CAREX 2.8 kind (two rotation blocks
// at the same frequency w, damped by -eps and +eps, one input, rank-one Q, in random orthonormal
// coordinates): a stabilizing solution exists for every eps > 0, with a margin of about
// eps^2 / 2 (2e-18 .. 5e-15 here). Every draw must either be solved with a certificate checked
// here independently in long double (relative residual of the returned X, K at the long double
// level of the double-rounded pair, X >= 0, closed loop stable) or be refused as a numerical
// failure -- never as a property of the problem. The solved count is a floor.
constexpr int kNearUncontrollableDraws = 20;
constexpr int kNearUncontrollableMinimumSolved = 14;
// The returned X and K are rounded to double: their CARE residual, evaluated in long double, is
// at the rounding level of double relative to the terms (measured <= 2e-16).
constexpr double kRoundedResidualTolerance = 1e-14;
TEST(RiccatiCollections, NearUncontrollablePairsAreSolvedOrRefusedNumerically) {
  using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> frequency(0.5, 2.0), exponent(-8.7, -7.0),
      entry(-1.0, 1.0);
  int solved = 0, certified = 0;
  for (int draw = 0; draw < kNearUncontrollableDraws; ++draw) {
    const double w = frequency(rng), eps = std::pow(10.0, exponent(rng));
    SCOPED_TRACE("draw " + std::to_string(draw) + ": w = " + std::to_string(w) +
                 ", eps = " + std::to_string(eps));
    MatrixXd A0(4, 4);
    A0 << -eps, w, 0, 0, -w, -eps, 0, 0, 0, 0, eps, w, 0, 0, -w, eps;
    MatrixXd M(4, 4);
    for (int i = 0; i < 16; ++i) M(i) = entry(rng);
    const MatrixXd T = Eigen::HouseholderQR<MatrixXd>(M).householderQ();
    const MatrixXd A = T * A0 * T.transpose();
    const MatrixXd B = T * MatrixXd::Ones(4, 1);
    const MatrixXd C = MatrixXd::Ones(1, 4) * T.transpose();
    const MatrixXd Q = C.transpose() * C, R = MatrixXd::Ones(1, 1);
    const Outcome out = Solve(false, A, B, Q, R, MatrixXd(), {});
    if (out.status != RiccatiStatus::kSuccess) {
      EXPECT_TRUE(out.status == RiccatiStatus::kIllConditioned ||
                  out.status == RiccatiStatus::kNotConverged)
          << ToString(out.status) << ": " << out.message;
      std::printf("  draw %2d: w = %.3f, eps = %.2e (margin ~%.1e) refused [%s]\n", draw, w, eps,
                  eps * eps / 2, ToString(out.status));
      continue;
    }
    ++solved;
    if (out.solution.method == kCertifiedMethod) ++certified;
    const RiccatiSolution& s = out.solution;
    ExpectProperties(false, s, A, B);
    const LongMatrix Al = A.cast<long double>(), Bl = B.cast<long double>(),
                     Ql = Q.cast<long double>(), Xl = s.X.cast<long double>(),
                     Kl = s.K.cast<long double>();
    const LongMatrix XA = Xl * Al, quadratic = Xl * Bl * Kl;
    const LongMatrix residual = XA + XA.transpose() - quadratic + Ql;
    const long double scale = Ql.norm() + 2 * XA.norm() + quadratic.norm();
    EXPECT_LE(static_cast<double>(residual.norm() / scale), kRoundedResidualTolerance);
    EXPECT_LE(static_cast<double>((Kl - Bl.transpose() * Xl).norm() / Kl.norm()),
              kRoundedResidualTolerance);
    Eigen::SelfAdjointEigenSolver<MatrixXd> x_eigen(s.X, Eigen::EigenvaluesOnly);
    EXPECT_GE(x_eigen.eigenvalues().minCoeff(), -1e-10 * x_eigen.eigenvalues().maxCoeff());
  }
  std::printf("  near-uncontrollable pairs: %d/%d solved (%d by the certified long double "
              "solve), the rest refused numerically\n",
              solved, kNearUncontrollableDraws, certified);
  EXPECT_GE(solved, kNearUncontrollableMinimumSolved);
  EXPECT_GE(certified, 1);
}

TEST(RiccatiCollections, CarexDefaultAndExtremeParameters) { CheckCollection("carex_mp.json", false, 40); }

TEST(RiccatiCollections, StiffLightlyDampedChains) { CheckCollection("chains_mp.json", false, 20); }

TEST(RiccatiCollections, WeightsOverTwelveDecadesContinuous) {
  CheckCollection("wide_spectrum_mp.json", false, 8);
}

TEST(RiccatiCollections, DarexDefaultAndExtremeParameters) { CheckCollection("darex_mp.json", true, 21); }

TEST(RiccatiCollections, WeightsOverTwelveDecadesDiscrete) {
  CheckCollection("wide_spectrum_dare_mp.json", true, 8);
}

// Problems without a stabilizing solution: the message must name the cause known by
// construction, and the status must say "property of the problem", not "numerical failure".
TEST(RiccatiCollections, RefusalsNameTheTrueCause) {
  const nlohmann::json data = Load("refusals.json");
  for (const auto& c : data["cases"]) {
    const std::string name = c["name"].get<std::string>();
    SCOPED_TRACE(name);
    const bool discrete = c["equation"].get<std::string>() == "dare";
    const std::string cause = c["cause"].get<std::string>();
    const Outcome out =
        Solve(discrete, Mat(c["A"]), Mat(c["B"]), Mat(c["Q"]), Mat(c["R"]), Mat(c["N"]), {});
    if (cause == "R") {
      EXPECT_EQ(out.status, RiccatiStatus::kInvalidInput) << out.message;
      EXPECT_NE(out.message.find("R is not positive definite"), std::string::npos) << out.message;
    } else {
      EXPECT_EQ(out.status, RiccatiStatus::kNoStabilizingSolution)
          << ToString(out.status) << ": " << out.message;
      EXPECT_NE(out.message.find(cause), std::string::npos) << out.message;
    }
    std::printf("  REFUSED %-18s expected '%s' (%s)\n     -> [%s] %s\n", name.c_str(),
                cause.c_str(), c["why"].get<std::string>().c_str(), ToString(out.status),
                out.message.c_str());
  }
}

// ------------------------------------------------------------------ DARE analytic and property

// Scalar DARE x = a^2 x - (a b x)^2 / (r + b^2 x) + q: with p = b^2/r the stabilizing root of
// p x^2 + (1 - a^2 - p q) x - q = 0 is the positive one.
TEST(DiscreteRiccati, ScalarMatchesClosedForm) {
  for (const double a : {0.5, 1.0, 2.0, -3.0}) {
    const double b = 0.7, q = 2.0, r = 0.3, p = b * b / r;
    const double lin = 1 - a * a - p * q;
    const double x = (-lin + std::sqrt(lin * lin + 4 * p * q)) / (2 * p);
    const RiccatiSolution s = SolveDiscreteRiccati(MatrixXd::Constant(1, 1, a),
                                                   MatrixXd::Constant(1, 1, b),
                                                   MatrixXd::Constant(1, 1, q),
                                                   MatrixXd::Constant(1, 1, r));
    EXPECT_NEAR(s.X(0, 0), x, 1e-13 * x) << "a = " << a;
    EXPECT_NEAR(s.K(0, 0), a * b * x / (r + b * b * x), 1e-13) << "a = " << a;
  }
}

// Random DARE problems with cross term and singular A in some draws: residual, stability,
// symmetry, X >= 0 (20 seeded draws, n = 1..9).
TEST(DiscreteRiccati, RandomProblemsProperties) {
  std::mt19937 generator(1217);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int rows, int cols) {
    MatrixXd M(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) M(i, j) = normal(generator);
    return M;
  };
  for (int draw = 0; draw < 20; ++draw) {
    const int n = 1 + draw % 9, m = 1 + draw % 3;
    MatrixXd A = 1.2 * random(n, n) / std::sqrt(double(n));
    if (draw % 4 == 0) A.col(0).setZero();  // singular A (delay-like state)
    const MatrixXd B = random(n, m), C = random(n, n);
    const MatrixXd R = MatrixXd::Identity(m, m) + 0.1 * random(m, m).cwiseAbs() *
                                                      random(m, m).cwiseAbs().transpose();
    const MatrixXd Rs = 0.5 * (R + R.transpose());
    const MatrixXd N = 0.2 * random(n, m);
    const MatrixXd Q = C.transpose() * C / n + 0.1 * MatrixXd::Identity(n, n) +
                       N * Rs.llt().solve(N.transpose());
    SCOPED_TRACE("draw " + std::to_string(draw));
    DiscreteRiccatiSolver solver;
    solver.compute(A, B, Q, Rs, N);
    ASSERT_EQ(solver.info(), RiccatiStatus::kSuccess) << solver.message();
    const RiccatiSolution& s = solver.solution();
    const MatrixXd S = Rs + B.transpose() * s.X * B;
    const MatrixXd K = S.ldlt().solve(B.transpose() * s.X * A + N.transpose());
    EXPECT_LE((K - s.K).norm(), 1e-10 * std::max(1.0, K.norm()));
    const MatrixXd res = A.transpose() * s.X * A - (A.transpose() * s.X * B + N) * K + Q - s.X;
    // The solver's own tolerance is 1e-10 relative to a larger denominator (it includes ||A'XA||
    // and the quadratic term); relative to ||X|| + ||Q|| the measured worst over the draws is
    // 1.0e-12, so 1e-11 leaves a factor of 10.
    EXPECT_LE(res.norm() / (s.X.norm() + Q.norm()), 1e-11);
    ExpectProperties(true, s, A, B);
    Eigen::SelfAdjointEigenSolver<MatrixXd> x_eigen(s.X);
    EXPECT_GE(x_eigen.eigenvalues().minCoeff(), -1e-12 * s.X.norm());
  }
}

// The DARE of a sampled system approaches the CARE as the sampling period h -> 0:
// X_d / h -> X_c for x+ = (I + hA) x + hB u with weights hQ, hR (first order in h).
TEST(DiscreteRiccati, SmallSamplingPeriodApproachesContinuous) {
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  A << 0, 1, -2, -0.1;
  B << 0, 1;
  const RiccatiSolution c = SolveContinuousRiccati(A, B, Q, R);
  double previous = 1e300;
  for (const double h : {1e-2, 1e-3, 1e-4}) {
    const MatrixXd Ad = MatrixXd::Identity(2, 2) + h * A;
    const RiccatiSolution d = SolveDiscreteRiccati(Ad, h * B, h * Q, h * R);
    const double difference = (d.X - c.X).norm() / c.X.norm();
    EXPECT_LT(difference, 10 * h) << "h = " << h;
    EXPECT_LT(difference, previous);
    previous = difference;
  }
}

TEST(DiscreteRiccati, UnitCircleModeUncontrollableIsRefused) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, 0.5;  // mode at z = 1, not reachable
  B << 0, 1;
  DiscreteRiccatiSolver solver;
  solver.compute(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  EXPECT_EQ(solver.info(), RiccatiStatus::kNoStabilizingSolution) << solver.message();
  EXPECT_NE(solver.message().find("not stabilizable"), std::string::npos) << solver.message();
  EXPECT_THROW(solver.solution(), ContractError);
}

TEST(DiscreteRiccati, UnitCircleModeUnobservableIsRefused) {
  MatrixXd A(2, 2), B = MatrixXd::Identity(2, 2), Q = MatrixXd::Zero(2, 2);
  A << -1, 0, 0, 0.5;  // mode at z = -1, Q = diag(0, 1) does not see it
  Q(1, 1) = 1.0;
  DiscreteRiccatiSolver solver;
  solver.compute(A, B, Q, MatrixXd::Identity(2, 2));
  EXPECT_EQ(solver.info(), RiccatiStatus::kNoStabilizingSolution) << solver.message();
  EXPECT_NE(solver.message().find("not detectable"), std::string::npos) << solver.message();
}

}  // namespace
}  // namespace frlq
