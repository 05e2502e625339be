// Exact margins (ComputeLoopMargins -> ComputeMarginsRefined) on lightly damped plants, against
// a brute-force reference that shares no code with the library path.
//
// Reference (provenance: this file, computed at test time): the plant response by a dense
// long-double LU solve of (sI - A) x = b at every frequency (no Schur form, no modal
// coordinates, no Hessenberg reduction), the controller a static PD gain (exact), and
//   - peaks of |S| and |S - 1/2|: the maximum over 200,000 log-spaced points, then three zooms
//     of 2,001 points each over ±2 spacings around each of the 20 largest local maxima (final
//     spacing ~1e-13 relative, far below the 1e-6 asked for);
//   - crossings: sign changes on the same dense grid, each bisected 100 times in long double.
// A lightly damped mode (ζ down to 1e-4) gives spikes of |S| only ~ζω wide: the old grid-only
// margins missed them by up to 10 %. The peaks are refined by Newton steps on the loop gain's
// exact derivatives; two property tests hold those derivatives to finite differences and the
// Newton peaks to the derivative-free (Brent) path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "control/controller.h"
#include "control/margins.h"
#include "linear/block_diagonal_response.h"
#include "linear/discretization.h"

namespace frlq {
namespace {

using Complex = std::complex<long double>;

// Agreement asked for by the issue (relative, on every margin and peak).
constexpr double kRelativeTolerance = 1e-6;

// Two masses (motor m1 with viscous friction, load m2) on a lightly damped spring; the
// measured position and velocity are those of the motor (collocated) or of the load.
StateSpace MakeTwoMassPlant(double m1, double m2, double k, double zeta, double friction,
                            bool collocated) {
  const double omega = std::sqrt(k * (m1 + m2) / (m1 * m2));
  const double c = 2.0 * zeta * omega * m1 * m2 / (m1 + m2);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4), B = Eigen::MatrixXd::Zero(4, 1);
  // x = [x1, v1, x2, v2]
  A(0, 1) = 1.0;
  A(1, 0) = -k / m1;
  A(1, 1) = -(c + friction) / m1;
  A(1, 2) = k / m1;
  A(1, 3) = c / m1;
  A(2, 3) = 1.0;
  A(3, 0) = k / m2;
  A(3, 1) = c / m2;
  A(3, 2) = -k / m2;
  A(3, 3) = -c / m2;
  B(1, 0) = 1.0 / m1;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(2, 4);
  C(0, collocated ? 0 : 2) = 1.0;
  C(1, collocated ? 1 : 3) = 1.0;
  StateSpace plant = MakeStateSpace(A, B, C);
  plant.input_names = {"command"};
  plant.output_names = {"carriage_position_m", "carriage_velocity_m_s"};
  return plant;
}

// L(ω) = -(dp P_p + dv P_v) for a static controller (D only), plant by long-double LU.
struct ReferenceLoop {
  Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> A;
  Eigen::Matrix<long double, Eigen::Dynamic, 1> b, cp, cv;
  long double dp = 0, dv = 0, T = 0;
  Complex operator()(long double omega) const {
    const Eigen::Index n = A.rows();
    const Complex s = T > 0 ? std::polar<long double>(1.0L, omega * T) : Complex(0.0L, omega);
    Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic> M =
        -A.cast<Complex>();
    M.diagonal().array() += s;
    const Eigen::Matrix<Complex, Eigen::Dynamic, 1> x =
        M.partialPivLu().solve(b.cast<Complex>());
    const Complex pp = cp.cast<Complex>().dot(x);  // dot conjugates the first: cp real
    const Complex pv = cv.cast<Complex>().dot(x);
    (void)n;
    return -(dp * pp + dv * pv);
  }
};

struct ReferenceMargins {
  double peak_s = 0, peak_half = 0, phase_margin = INFINITY, gain_margin = INFINITY;
};

template <typename F>
long double Bisect(const F& f, long double a, long double b) {
  long double fa = f(a);
  for (int i = 0; i < 100; ++i) {
    const long double m = 0.5L * (a + b), fm = f(m);
    if ((fm > 0) == (fa > 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5L * (a + b);
}

ReferenceMargins BruteForce(const ReferenceLoop& L, double lo, double hi) {
  constexpr int kPoints = 200000;
  std::vector<long double> w(kPoints);
  std::vector<Complex> l(kPoints);
  for (int k = 0; k < kPoints; ++k) {
    w[k] = std::exp(std::log((long double)lo) +
                    (std::log((long double)hi) - std::log((long double)lo)) * k / (kPoints - 1));
    l[k] = L(w[k]);
  }
  ReferenceMargins r;
  auto S = [&](long double omega) { return 1.0L / (1.0L + L(omega)); };
  for (int which = 0; which < 2; ++which) {
    auto f = [&](long double omega) {
      const Complex s = S(omega);
      return which == 0 ? std::abs(s) : std::abs(s - 0.5L);
    };
    std::vector<std::pair<long double, int>> maxima;
    for (int k = 0; k < kPoints; ++k) {
      const Complex s = 1.0L / (1.0L + l[k]);
      const long double v = which == 0 ? std::abs(s) : std::abs(s - 0.5L);
      maxima.push_back({v, k});
    }
    // Local maxima (including the ends), largest 20.
    std::vector<std::pair<long double, int>> local;
    for (int k = 0; k < kPoints; ++k) {
      const long double v = maxima[k].first;
      if ((k == 0 || v >= maxima[k - 1].first) && (k + 1 == kPoints || v >= maxima[k + 1].first))
        local.push_back(maxima[k]);
    }
    std::sort(local.rbegin(), local.rend());
    long double best = 0;
    for (std::size_t j = 0; j < std::min<std::size_t>(20, local.size()); ++j) {
      const int k = local[j].second;
      long double a = w[std::max(k - 1, 0)], b = w[std::min(k + 1, kPoints - 1)];
      long double center = w[k], value = local[j].first;
      for (int zoom = 0; zoom < 3; ++zoom) {
        const int n = 2001;
        long double best_w = center;
        for (int i = 0; i < n; ++i) {
          const long double x = std::exp(std::log(a) + (std::log(b) - std::log(a)) * i / (n - 1));
          const long double v = f(x);
          if (v > value) {
            value = v;
            best_w = x;
          }
        }
        const long double step = std::pow(b / a, 1.0L / (n - 1));
        center = best_w;
        a = std::max(center / (step * step), (long double)lo);
        b = std::min(center * step * step, (long double)hi);
      }
      best = std::max(best, value);
    }
    (which == 0 ? r.peak_s : r.peak_half) = static_cast<double>(best);
  }
  for (int k = 0; k + 1 < kPoints; ++k) {
    const long double m0 = std::abs(l[k]) - 1, m1 = std::abs(l[k + 1]) - 1;
    if ((m0 > 0) != (m1 > 0)) {
      const long double wc =
          Bisect([&](long double x) { return std::abs(L(x)) - 1.0L; }, w[k], w[k + 1]);
      double pm = 180.0 + static_cast<double>(std::arg(L(wc))) * 180.0 / std::numbers::pi;
      pm = std::fmod(pm + 180.0, 360.0);
      if (pm <= 0) pm += 360.0;
      pm -= 180.0;
      if (std::abs(pm) < std::abs(r.phase_margin)) r.phase_margin = pm;
    }
    const long double i0 = l[k].imag(), i1 = l[k + 1].imag();
    if ((i0 > 0) != (i1 > 0) && (l[k].real() < 0 || l[k + 1].real() < 0)) {
      const long double wp = Bisect([&](long double x) { return L(x).imag(); }, w[k], w[k + 1]);
      const Complex at = L(wp);
      if (at.real() < 0) {
        const double factor = static_cast<double>(1.0L / std::abs(at));
        if (factor > 1.0 && factor < r.gain_margin) r.gain_margin = factor;
      }
    }
  }
  return r;
}

ReferenceLoop MakeReference(const StateSpace& plant, double kp, double kd, double T) {
  const StateSpace p = T > 0 ? DiscretizeZeroOrderHold(plant, T) : plant;
  ReferenceLoop L;
  L.A = p.A.cast<long double>();
  L.b = p.B.col(0).cast<long double>();
  L.cp = p.C.row(0).transpose().cast<long double>();
  L.cv = p.C.row(1).transpose().cast<long double>();
  // MakePdController: u = Kp (r - y_p) - Kd y_v -> dp = -Kp, dv = -Kd.
  L.dp = -kp;
  L.dv = -kd;
  L.T = T;
  return L;
}

void ExpectRelative(double value, double reference, const char* what, int draw) {
  if (std::isinf(reference)) {
    EXPECT_TRUE(std::isinf(value)) << what << " draw " << draw;
    return;
  }
  EXPECT_NEAR(value, reference, kRelativeTolerance * std::max(1.0, std::abs(reference)))
      << what << " draw " << draw;
}

// Property over 20 random lightly damped two-mass plants (ζ from 1e-4 to 1e-2, resonance from
// 30 to 3000 rad/s, collocated or not), continuous and sampled-data PD loops.
TEST(MarginsRefinedTest, LightlyDampedPlantsAgreeWithBruteForceReference) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int draw = 0; draw < 20; ++draw) {
    const double m1 = 0.5 + u(rng), m2 = 0.2 + 2.0 * u(rng);
    const double omega_res = 30.0 * std::pow(100.0, u(rng));
    const double k = omega_res * omega_res * m1 * m2 / (m1 + m2);
    const double zeta = std::pow(10.0, -4.0 + 2.0 * u(rng));
    const bool collocated = draw % 2 == 0;
    const StateSpace plant = MakeTwoMassPlant(m1, m2, k, zeta, 0.5 * u(rng), collocated);
    // PD with crossover well below the resonance (about 3..15 rad/s).
    const double wc = 3.0 + 12.0 * u(rng);
    const double kp = (m1 + m2) * wc * wc / 2.0, kd = (m1 + m2) * wc * 1.2;
    const bool sampled = draw % 4 >= 2;
    const double T = sampled ? 1e-3 : 0.0;
    StateSpace controller = MakePdController({kp, kd});
    if (sampled) {
      controller =
          DiscretizeController(controller, 1.0 / T, ControllerDiscretization::kZeroOrderHold);
    }
    MarginOptions options;
    options.omega_min_rad_s = 0.1;
    options.omega_max_rad_s = 1e4;
    const LoopMargins m = ComputeLoopMargins(plant, controller, {}, options);
    const double hi = sampled ? 0.999 * std::numbers::pi / T : options.omega_max_rad_s;
    const ReferenceMargins ref =
        BruteForce(MakeReference(plant, kp, kd, T), options.omega_min_rad_s, std::min(hi, 1e4));
    ExpectRelative(m.peak_sensitivity, ref.peak_s, "max|S|", draw);
    ExpectRelative(2.0 / m.disk_margin, 2.0 * ref.peak_half, "max|S-1/2|", draw);
    ExpectRelative(m.phase_margin_deg, ref.phase_margin, "phase margin", draw);
    ExpectRelative(m.gain_margin, ref.gain_margin, "gain margin", draw);
  }
}

// A loop gain without derivatives: ComputeMarginsRefined then refines the peaks by Brent's
// method (the derivative-free path), which the Newton path must reproduce.
class WithoutDerivatives : public LoopGainFunction {
 public:
  explicit WithoutDerivatives(const LoopGainFunction& loop) : loop_(loop) {}
  std::complex<double> operator()(double omega) const override { return loop_(omega); }

 private:
  const LoopGainFunction& loop_;
};

// A random lightly damped two-mass loop closed by a PD with a first-order lag on the position
// path (one controller state, so the controller's derivatives are exercised too).
struct RandomLoop {
  StateSpace plant, controller;
  double T = 0.0;
};

RandomLoop MakeRandomLoop(std::mt19937_64& rng, int draw) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double m1 = 0.5 + u(rng), m2 = 0.2 + 2.0 * u(rng);
  const double omega_res = 30.0 * std::pow(100.0, u(rng));
  const double k = omega_res * omega_res * m1 * m2 / (m1 + m2);
  const double zeta = std::pow(10.0, -4.0 + 2.0 * u(rng));
  RandomLoop loop;
  loop.plant = MakeTwoMassPlant(m1, m2, k, zeta, 0.5 * u(rng), draw % 2 == 0);
  const double wc = 3.0 + 12.0 * u(rng);
  const double kp = (m1 + m2) * wc * wc / 2.0, kd = (m1 + m2) * wc * 1.2;
  const double lag = 20.0 * wc * (1.0 + u(rng));  // rad/s, well above the crossover
  // u = -kp lag/(s + lag) y_p - kd y_v:  xc' = -lag xc + y_p, u = -kp lag xc - kd y_v.
  loop.controller =
      MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -lag), Eigen::RowVector3d(0.0, 1.0, 0.0),
                     Eigen::MatrixXd::Constant(1, 1, -kp * lag));
  loop.controller.D = Eigen::RowVector3d(0.0, 0.0, -kd);
  loop.T = draw % 4 >= 2 ? 1e-3 : 0.0;
  if (loop.T > 0.0) {
    loop.controller = DiscretizeController(loop.controller, 1.0 / loop.T,
                                           ControllerDiscretization::kZeroOrderHold);
  }
  return loop;
}

BlockDiagonalFrequencyResponse PlantResponse(const RandomLoop& loop) {
  const StateSpace p = loop.T > 0.0 ? DiscretizeZeroOrderHold(loop.plant, loop.T) : loop.plant;
  return BlockDiagonalFrequencyResponse(p.A, p.B.col(0), p.C, loop.T);
}

// Property over 20 random lightly damped loops (continuous and sampled-data): the loop gain's
// analytic dL/dω and d²L/dω² agree with central differences (step 1e-3 of the distance to the
// nearest pole: truncation ~1e-6 relative).
TEST(MarginsRefinedTest, LoopGainDerivativesAgreeWithFiniteDifferences) {
  constexpr double kFirstTolerance = 1e-5, kSecondTolerance = 1e-4;
  std::mt19937_64 rng(7);
  for (int draw = 0; draw < 20; ++draw) {
    const RandomLoop loop = MakeRandomLoop(rng, draw);
    const BlockDiagonalFrequencyResponse plant = PlantResponse(loop);
    const ControllerFrequencyResponse controller(loop.controller);
    const PlantControllerLoopGain L(plant, controller);
    ASSERT_TRUE(L.has_derivatives());
    for (double w : {0.5, 7.0, 60.0, 900.0}) {
      // Far above the crossover |L| falls to 1e-19 through cancelling modal terms, where no
      // relative comparison means anything (and margins do not look).
      if (std::abs(L(w)) < 1e-6) continue;
      // Step 1e-3 of the distance to the nearest pole of L (plant or controller; continuous
      // equivalent for the discrete ones): a resonance 1e-4 ω wide would otherwise make the
      // differences, not the derivatives, wrong. Truncation then ~1e-6 relative, rounding less.
      double distance = w;
      auto nearest = [&](const Eigen::VectorXcd& poles) {
        for (const std::complex<double>& p : poles) {
          const std::complex<double> s = loop.T > 0.0 ? std::log(p) / loop.T : p;
          distance = std::min(distance, std::abs(std::complex<double>(0.0, w) - s));
        }
      };
      nearest(plant.eigenvalues());
      nearest(loop.controller.A.eigenvalues());
      const double h = 1e-3 * distance;
      const LoopGainDerivatives d = L.WithDerivatives(w);
      const std::complex<double> first = (L(w + h) - L(w - h)) / (2.0 * h);
      const std::complex<double> second = (L(w + h) - 2.0 * L(w) + L(w - h)) / (h * h);
      EXPECT_LE(std::abs(d.value - L(w)), 1e-10 * std::abs(L(w))) << draw << " " << w;
      EXPECT_LE(std::abs(d.first - first), kFirstTolerance * std::abs(first)) << draw << " " << w;
      EXPECT_LE(std::abs(d.second - second), kSecondTolerance * std::abs(second))
          << draw << " " << w;
    }
  }
}

// Property over 20 random lightly damped loops: the peaks refined by Newton steps on the exact
// derivatives equal those refined by Brent's method (the derivative-free path) to 1e-10
// relative, and every other margin is the same (crossings do not use derivatives).
TEST(MarginsRefinedTest, NewtonPeakRefinementEqualsBrentOnLightlyDampedLoops) {
  constexpr double kAgreement = 1e-10;  // both converge to ~1e-14 on these loops
  std::mt19937_64 rng(11);
  for (int draw = 0; draw < 20; ++draw) {
    const RandomLoop loop = MakeRandomLoop(rng, draw);
    const BlockDiagonalFrequencyResponse plant = PlantResponse(loop);
    const ControllerFrequencyResponse controller(loop.controller);
    const PlantControllerLoopGain exact(plant, controller);
    MarginOptions options;
    const Eigen::VectorXd base = MarginFrequencyGrid(options, loop.T);
    const Eigen::VectorXd omega = MarginGridWithModes(
        base, LightlyDampedFrequencies(plant.eigenvalues(), loop.T, base[0],
                                       base[base.size() - 1], options));
    Eigen::VectorXcd samples(omega.size());
    for (Eigen::Index k = 0; k < omega.size(); ++k) samples[k] = exact(omega[k]);
    const LoopMargins newton =
        ComputeMarginsRefined(omega, samples, exact, LoopStability::kStable, options);
    const LoopMargins brent = ComputeMarginsRefined(omega, samples, WithoutDerivatives(exact),
                                                    LoopStability::kStable, options);
    EXPECT_NEAR(newton.peak_sensitivity, brent.peak_sensitivity,
                kAgreement * brent.peak_sensitivity) << draw;
    EXPECT_NEAR(newton.disk_margin, brent.disk_margin, kAgreement * brent.disk_margin) << draw;
    EXPECT_EQ(newton.phase_margin_deg, brent.phase_margin_deg) << draw;
    EXPECT_EQ(newton.gain_margin, brent.gain_margin) << draw;
    // The peak's frequency: a flat peak pins it only to ~sqrt(rounding / curvature).
    EXPECT_NEAR(newton.peak_sensitivity_rad_s, brent.peak_sensitivity_rad_s,
                1e-5 * brent.peak_sensitivity_rad_s) << draw;
  }
}

// Analytic case for the refinement itself: L = k/(s(s+1)), PM and max|S| in closed form,
// now to 1e-9 (the grid-only version is good to ~1e-4 at 3000 points).
TEST(MarginsRefinedTest, IntegratorWithLagIsExact) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(2, 2);
  A << 0, 1, 0, -1;
  B << 0, 1;
  C.setIdentity();
  StateSpace plant = MakeStateSpace(A, B, C);
  plant.input_names = {"command"};
  plant.output_names = {"carriage_position_m", "carriage_velocity_m_s"};
  const double k = 1.0;
  const LoopMargins m = ComputeLoopMargins(plant, MakePdController({k, 0.0}));
  const double wc = std::sqrt((-1.0 + std::sqrt(1.0 + 4.0 * k * k)) / 2.0);
  EXPECT_NEAR(m.gain_crossover_rad_s, wc, 1e-9 * wc);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - std::atan(wc) * 180.0 / std::numbers::pi, 1e-8);
  const double x = (1.0 + std::sqrt(3.0)) / 2.0;
  const double peak = std::sqrt(x * (x + 1.0) / (x * x - x + 1.0));
  EXPECT_NEAR(m.peak_sensitivity, peak, 1e-12 * peak);
  EXPECT_NEAR(m.peak_sensitivity_rad_s, std::sqrt(x), 1e-6 * std::sqrt(x));
}

}  // namespace
}  // namespace frlq
