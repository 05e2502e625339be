#include "control/margins.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/input_error.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/block_diagonal_response.h"
#include "linear/complex_reciprocal.h"

namespace frlq {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Relative rounding of a double (2^-53): the peak refinement's value-convergence threshold.
constexpr double kValueRounding = 0x1p-53;
// A Newton step whose predicted gain in φ = ln(value²) is below this is not evaluated: its
// value is the quadratic model's, φ + ½ |φ' step|. The model's error is the cubic term,
// O(|φ'''| step³); for a peak of width w in log ω (φ'' ~ 1/w², φ''' ~ 1/w³, the lightly damped
// spike's scaling) that is O(gain^1.5) ~ 3e-17 here, below rounding of the value.
constexpr double kExtrapolatedGain = 1e-11;

double WrapDegrees(double degrees) {
  // To (-180, 180].
  double wrapped = std::fmod(degrees + 180.0, 360.0);
  if (wrapped <= 0.0) wrapped += 360.0;
  return wrapped - 180.0;
}

// Root of f on [a, b] (f(a), f(b) of opposite signs or zero) by the Illinois variant of false
// position, in the variable it is given (log ω here); stops when the bracket is below `tol`.
template <typename F>
double BracketedRoot(const F& f, double a, double b, double fa, double fb, double tol) {
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  int side = 0;
  for (int iteration = 0; iteration < 200 && std::abs(b - a) > tol; ++iteration) {
    double c = (a * fb - b * fa) / (fb - fa);
    if (!(c > std::min(a, b) && c < std::max(a, b))) c = 0.5 * (a + b);
    const double fc = f(c);
    if (fc == 0.0 || !std::isfinite(fc)) return c;
    if ((fc > 0.0) == (fb > 0.0)) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return std::abs(fa) < std::abs(fb) ? a : b;
}

// Maximum of f on [a, b] by Brent's method (golden section with parabolic steps, "localmin" of
// Brent 1973 applied to -f), starting from x0 inside. Returns the argument; *value gets f there.
// fa, fb: f at the bracket ends when known (NaN otherwise). They seed Brent's two previous
// points w, v, so the first step is already parabolic through (a, x0, b) instead of a golden
// section: on the margin grid's peaks that saves about a quarter of the evaluations.
template <typename F>
double BracketedMaximum(const F& f, double a, double b, double x0, double f0, double fa,
                        double fb, double tol, double* value) {
  constexpr double kGolden = 0.3819660112501051;
  double x = x0, w = x0, v = x0;
  double fx = -f0, fw = fx, fv = fx;
  double e = 0.0;
  if (std::isfinite(fa) && std::isfinite(fb) && a < x0 && x0 < b) {
    // w the better of the ends, v the other (Brent's invariant: fx <= fw <= fv, for -f).
    const bool a_better = -fa <= -fb;
    w = a_better ? a : b;
    fw = a_better ? -fa : -fb;
    v = a_better ? b : a;
    fv = a_better ? -fb : -fa;
    e = b - a;  // a previous step as large as the bracket: the parabola is accepted at once
  }
  double d = 0.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double m = 0.5 * (a + b);
    const double tol1 = tol + 1e-15 * std::abs(x), tol2 = 2.0 * tol1;
    if (std::abs(x - m) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double e_old = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = x < m ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x < m ? b : a) - x;
      d = kGolden * e;
    }
    const double u = x + (std::abs(d) >= tol1 ? d : (d > 0.0 ? tol1 : -tol1));
    const double fu = -f(u);
    if (fu <= fx) {
      if (u < x) b = x; else a = x;
      v = w; fv = fw; w = x; fw = fx; x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw; w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  *value = -fx;
  return x;
}

// The peak functions in x = log ω from L and its ω-derivatives: which = 0: φ = ln|S|² =
// -ln|1 + L|²; which = 1: φ = ln(4|S - 1/2|²) = ln|1 - L|² - ln|1 + L|². `value` is |S| or
// |S - 1/2| itself; φ is never needed (no log), only its first two derivatives.
struct PeakPoint {
  double value = 0.0, first = 0.0, second = 0.0;
};

PeakPoint PeakFunctionAt(const LoopGainDerivatives& g, double omega, int which) {
  // d/dx = ω d/dω, d²/dx² = ω² d²/dω² + ω d/dω.
  const std::complex<double> L = g.value, Lx = omega * g.first;
  const std::complex<double> Lxx = omega * omega * g.second + Lx;
  const double lx2 = std::norm(Lx);
  const std::complex<double> plus = 1.0 + L;
  const double v = std::norm(plus);
  const double v1 = 2.0 * (std::conj(plus) * Lx).real() / v;                // v'/v
  const double v2 = 2.0 * (lx2 + (std::conj(plus) * Lxx).real()) / v;       // v''/v
  PeakPoint p;
  p.first = -v1;
  p.second = -v2 + v1 * v1;
  if (which == 0) {
    p.value = 1.0 / std::sqrt(v);
    return p;
  }
  const std::complex<double> minus = 1.0 - L;
  const double u = std::norm(minus);
  const double u1 = -2.0 * (std::conj(minus) * Lx).real() / u;              // u'/u
  const double u2 = 2.0 * (lx2 - (std::conj(minus) * Lxx).real()) / u;      // u''/u
  p.first += u1;
  p.second += u2 - u1 * u1;
  p.value = std::sqrt(u / v) / 2.0;
  return p;
}

// Maximum of a smooth peak function on [a, b] (a local maximum inside or at an end) by Newton
// steps on φ' with φ'' from the exact derivatives, safeguarded by the bracket: every point's φ'
// sign moves one end of [a, b] (φ' > 0: the maximum is to the right), and a step that leaves
// the bracket or meets φ'' >= 0 (not concave) is a bisection of it. Quadratic convergence from
// the grid's parabola: typically 3-4 evaluations to a step below `tol`. Returns the best point
// evaluated and its value in *value; false (nothing usable) when a value or derivative is not
// finite (the caller then uses Brent's method).
template <typename F>
bool NewtonMaximum(const F& at, double a, double b, double x0, double tol, double* x_best,
                   double* value) {
  double lo = a, hi = b, x = x0;
  double best = -kInfinity, best_x = x0;
  // The previous point's x and φ'': their secant with this point's φ'' estimates φ''' for a
  // Halley step (no third derivative is evaluated).
  double x_previous = kInfinity, second_previous = 0.0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const PeakPoint p = at(x);
    if (!(std::isfinite(p.value) && std::isfinite(p.first) && std::isfinite(p.second))) {
      return false;
    }
    if (p.value > best) {
      best = p.value;
      best_x = x;
    }
    if (p.first > 0.0) {
      lo = x;
    } else if (p.first < 0.0) {
      hi = x;
    } else {
      break;  // stationary
    }
    double next = 0.5 * (lo + hi);
    if (p.second < 0.0) {
      const double newton = x - p.first / p.second;
      if (newton > lo && newton < hi) {
        // Converged also when the step's predicted gain, ½ |φ' step| in ln(value²), is below
        // rounding (the value is then exact to the last bit; the frequency to |step|), or
        // below kExtrapolatedGain (the step is then taken on the quadratic model, unevaluated).
        const double gain = 0.5 * std::abs(p.first * (newton - x));
        if (gain <= kValueRounding) break;
        if (gain <= kExtrapolatedGain) {
          const double extrapolated = p.value * (1.0 + 0.5 * gain);  // value = exp(φ/2)
          if (extrapolated > best) {
            best = extrapolated;
            best_x = newton;
          }
          break;
        }
        next = newton;
        // Halley's step on φ' with φ''' from the secant of φ'' through the previous point:
        // step = Newton's / (1 + φ''' newton_step / (2 φ'')). The error after a Newton step is
        // ~ (φ'''/2φ'') step², which this removes up to the secant's error; on the margin peaks
        // it saves about one evaluation in three. Taken only when the correction factor is
        // moderate ([0.5, 2]: the cubic model is trustworthy) and the step stays in the
        // bracket; the convergence test above is on Newton's step either way.
        if (std::isfinite(x_previous) && x != x_previous) {
          const double third = (p.second - second_previous) / (x - x_previous);
          const double step = newton - x;
          const double factor = 1.0 + third * step / (2.0 * p.second);
          if (factor >= 0.5 && factor <= 2.0) {
            const double halley = x + step / factor;
            if (halley > lo && halley < hi) next = halley;
          }
        }
      }
    }
    x_previous = x;
    second_previous = p.second;
    if (std::abs(next - x) <= tol + 1e-15 * std::abs(x)) break;
    x = next;
  }
  *x_best = best_x;
  *value = best;
  return true;
}

// Fills the disk-margin fields from max|S| and max|S - 1/2|.
void SetDiskMargins(double peak_s, double peak_s_minus_half, LoopMargins& margins) {
  const double alpha = peak_s_minus_half > 0.0 ? 1.0 / peak_s_minus_half : kInfinity;
  margins.disk_margin = alpha;
  margins.disk_gain_low = alpha >= 2.0 ? 0.0 : (2.0 - alpha) / (2.0 + alpha);
  margins.disk_gain_high = alpha >= 2.0 ? kInfinity : (2.0 + alpha) / (2.0 - alpha);
  margins.disk_phase_deg = 2.0 * std::atan(alpha / 2.0) * 180.0 / kPi;
  const double alpha_s = 1.0 / peak_s;
  margins.sensitivity_disk_margin = alpha_s;
  margins.sensitivity_disk_gain_low = 1.0 / (1.0 + alpha_s);
  margins.sensitivity_disk_gain_high = alpha_s >= 1.0 ? kInfinity : 1.0 / (1.0 - alpha_s);
  margins.sensitivity_disk_phase_deg = 2.0 * std::asin(std::min(1.0, alpha_s / 2.0)) * 180.0 / kPi;
}

}  // namespace

bool MarginOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = text;
    return false;
  };
  if (!(omega_min_rad_s > 0.0 && std::isfinite(omega_min_rad_s))) {
    return fail("MarginOptions.omega_min_rad_s = " + std::to_string(omega_min_rad_s) +
                ": must be finite and > 0");
  }
  if (!(omega_max_rad_s > omega_min_rad_s && std::isfinite(omega_max_rad_s))) {
    return fail("MarginOptions.omega_max_rad_s = " + std::to_string(omega_max_rad_s) +
                ": must be finite and > omega_min_rad_s");
  }
  if (num_points < 16) {
    return fail("MarginOptions.num_points = " + std::to_string(num_points) + ": must be >= 16");
  }
  if (!(refine_relative_tolerance >= 1e-15 && refine_relative_tolerance <= 1e-3)) {
    return fail("MarginOptions.refine_relative_tolerance = " +
                std::to_string(refine_relative_tolerance) + ": must be in [1e-15, 1e-3]");
  }
  if (!(mode_damping_threshold >= 0.0 && mode_damping_threshold <= 1.0)) {
    return fail("MarginOptions.mode_damping_threshold = " +
                std::to_string(mode_damping_threshold) + ": must be in [0, 1]");
  }
  return true;
}

std::string LoopMargins::BriefReport() const {
  std::ostringstream text;
  text.precision(4);
  text << ToString(closed_loop_stability) << ": GM " << gain_margin_db << " dB";
  if (std::isfinite(phase_crossover_rad_s)) text << " at " << phase_crossover_rad_s << " rad/s";
  text << ", PM " << phase_margin_deg << " deg";
  if (std::isfinite(gain_crossover_rad_s)) text << " at " << gain_crossover_rad_s << " rad/s";
  text << ", disk alpha " << disk_margin << " (gain [" << disk_gain_low << ", " << disk_gain_high
       << "], phase +-" << disk_phase_deg << " deg), max|S| " << peak_sensitivity;
  return text.str();
}

// Crossings are located between adjacent samples and interpolated linearly in log ω, with the
// quantity that crosses (log|L| or the unwrapped phase) as the interpolation variable; the grid
// is dense enough (hundreds of points per decade) that the interpolation error is far below the
// number of digits reported.
LoopMargins ComputeMarginsFromResponse(const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                       const Eigen::Ref<const Eigen::VectorXcd>& loop_gain,
                                       LoopStability stability) {
  const Eigen::Index count = omega_rad_s.size();
  Require(count >= 2 && loop_gain.size() == count,
          "ComputeMarginsFromResponse: need >= 2 frequencies and as many loop-gain samples");
  for (Eigen::Index k = 1; k < count; ++k) {
    Require(omega_rad_s[k] > omega_rad_s[k - 1] && omega_rad_s[k - 1] > 0.0,
            "ComputeMarginsFromResponse: frequencies must be positive and strictly increasing");
  }
  LoopMargins margins;
  margins.closed_loop_stability = stability;

  Eigen::VectorXd log_magnitude(count), phase_deg(count), log_omega(count);
  for (Eigen::Index k = 0; k < count; ++k) {
    log_magnitude[k] = std::log(std::abs(loop_gain[k]));
    phase_deg[k] = std::arg(loop_gain[k]) * 180.0 / kPi;
    log_omega[k] = std::log(omega_rad_s[k]);
    if (k > 0) {
      // Unwrap: keep consecutive phase differences within ±180°.
      double step = phase_deg[k] - phase_deg[k - 1];
      step -= 360.0 * std::round(step / 360.0);
      phase_deg[k] = phase_deg[k - 1] + step;
    }
    const std::complex<double> sensitivity = 1.0 / (1.0 + loop_gain[k]);
    const double s_abs = std::abs(sensitivity);
    if (s_abs > margins.peak_sensitivity || k == 0) {
      margins.peak_sensitivity = s_abs;
      margins.peak_sensitivity_rad_s = omega_rad_s[k];
    }
    margins.disk_margin = std::max(margins.disk_margin, std::abs(sensitivity - 0.5));
  }
  // (disk_margin temporarily holds max|S - 1/2|.)
  const double peak_s_minus_half = margins.disk_margin;

  for (Eigen::Index k = 0; k + 1 < count; ++k) {
    const double m0 = log_magnitude[k], m1 = log_magnitude[k + 1];
    // Gain crossover |L| = 1.
    if ((m0 > 0.0) != (m1 > 0.0) && std::isfinite(m0) && std::isfinite(m1)) {
      const double t = m0 / (m0 - m1);
      const double phase = phase_deg[k] + t * (phase_deg[k + 1] - phase_deg[k]);
      const double omega = std::exp(log_omega[k] + t * (log_omega[k + 1] - log_omega[k]));
      const double pm = WrapDegrees(180.0 + phase);
      if (!std::isfinite(margins.gain_crossover_rad_s) ||
          std::abs(pm) < std::abs(margins.phase_margin_deg)) {
        margins.phase_margin_deg = pm;
        margins.gain_crossover_rad_s = omega;
        margins.delay_margin_s = pm > 0.0 ? pm * kPi / 180.0 / omega : 0.0;
      }
    }
    // Phase crossovers: the unwrapped phase passes -180° + j·360° for some integer j.
    const double p0 = phase_deg[k], p1 = phase_deg[k + 1];
    const double lo = std::min(p0, p1), hi = std::max(p0, p1);
    if (hi == lo) continue;
    // Targets in (lo, hi]: a crossing exactly at a sample is counted once.
    for (double j = std::floor((lo + 180.0) / 360.0) + 1.0; - 180.0 + 360.0 * j <= hi; j += 1.0) {
      const double target = -180.0 + 360.0 * j;
      const double t = (target - p0) / (p1 - p0);
      const double log_mag = m0 + t * (m1 - m0);
      const double omega = std::exp(log_omega[k] + t * (log_omega[k + 1] - log_omega[k]));
      const double factor = std::exp(-log_mag);
      if (factor > 1.0 && factor < margins.gain_margin) {
        margins.gain_margin = factor;
        margins.phase_crossover_rad_s = omega;
      } else if (factor < 1.0 && factor > margins.lower_gain_margin) {
        margins.lower_gain_margin = factor;
        margins.lower_phase_crossover_rad_s = omega;
      }
    }
  }
  margins.gain_margin_db = 20.0 * std::log10(margins.gain_margin);

  // Symmetric disk (σ = 0).
  const double alpha = peak_s_minus_half > 0.0 ? 1.0 / peak_s_minus_half : kInfinity;
  margins.disk_margin = alpha;
  margins.disk_gain_low = alpha >= 2.0 ? 0.0 : (2.0 - alpha) / (2.0 + alpha);
  margins.disk_gain_high = alpha >= 2.0 ? kInfinity : (2.0 + alpha) / (2.0 - alpha);
  margins.disk_phase_deg = 2.0 * std::atan(alpha / 2.0) * 180.0 / kPi;
  // Sensitivity disk (σ = 1).
  const double alpha_s = 1.0 / margins.peak_sensitivity;
  margins.sensitivity_disk_margin = alpha_s;
  margins.sensitivity_disk_gain_low = 1.0 / (1.0 + alpha_s);
  margins.sensitivity_disk_gain_high = alpha_s >= 1.0 ? kInfinity : 1.0 / (1.0 - alpha_s);
  margins.sensitivity_disk_phase_deg = 2.0 * std::asin(std::min(1.0, alpha_s / 2.0)) * 180.0 / kPi;

  std::ostringstream text;
  text << "margins on " << count << " frequencies in [" << omega_rad_s[0] << ", "
       << omega_rad_s[count - 1] << "] rad/s; closed loop " << ToString(stability);
  margins.message = text.str();
  return margins;
}

// Refinement. The grid brackets: a gain crossover between samples where |L| - 1 changes sign; a
// phase crossover (L on the negative real axis) where Im L changes sign with Re L < 0; a peak of
// |S| or |S - 1/2| at a local maximum of the samples. Each is then located on the exact L in
// log ω. Only the largest few local maxima of each peak function are refined (a maximum far
// below the largest sample cannot become the peak: within one grid interval a smooth peak
// rises by a small fraction, and the narrow spikes sit at inserted mode frequencies).
LoopMargins ComputeMarginsRefined(const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                  const Eigen::Ref<const Eigen::VectorXcd>& loop_gain,
                                  const LoopGainFunction& exact, LoopStability stability,
                                  const MarginOptions& options) {
  const Eigen::Index count = omega_rad_s.size();
  if (!(count >= 2 && loop_gain.size() == count)) {
    throw ContractError(
        "ComputeMarginsRefined: need >= 2 frequencies and as many loop-gain samples");
  }
  for (Eigen::Index k = 1; k < count; ++k) {
    if (!(omega_rad_s[k] > omega_rad_s[k - 1] && omega_rad_s[k - 1] > 0.0)) {
      throw ContractError(
          "ComputeMarginsRefined: frequencies must be positive and strictly increasing");
    }
  }
  const double tol = options.refine_relative_tolerance;  // in log ω = relative in ω
  LoopMargins margins;
  margins.closed_loop_stability = stability;
  // The root and peak searches end on a point they evaluated, and each result is then evaluated
  // once more at that point: a two-entry memo of the last evaluations saves those calls.
  struct Memo {
    double omega = std::numeric_limits<double>::quiet_NaN();
    std::complex<double> L;
  };
  std::array<Memo, 2> memo;
  auto L_of = [&](double omega) {
    for (const Memo& m : memo) {
      if (m.omega == omega) return m.L;
    }
    const std::complex<double> L = exact(omega);
    memo[1] = memo[0];
    memo[0] = Memo{omega, L};
    return L;
  };
  auto L_at_log = [&](double log_omega) { return L_of(std::exp(log_omega)); };
  // Moduli as sqrt(|.|^2) instead of std::abs (hypot, ~20 ns a call, 6 % of an evaluation
  // with margins); hypot only where a square could overflow or underflow (|L| beyond ~1e150).
  auto modulus = [](std::complex<double> z) {
    const double squared = std::norm(z);
    return squared > 1e-300 && squared < 1e300 ? std::sqrt(squared) : std::abs(z);
  };
  auto log_magnitude = [&](double log_omega) { return std::log(modulus(L_at_log(log_omega))); };
  // Im(L)/|L| = sin(arg L): zero on the real axis, sign as Im L, bounded (well scaled).
  auto normalized_imag = [&](double log_omega) {
    const std::complex<double> L = L_at_log(log_omega);
    return L.imag() / modulus(L);
  };
  // |S| = 1/|1 + L| and |S - 1/2| = |1 - L| / (2 |1 + L|): no complex division.
  auto s_abs = [&](double log_omega) { return 1.0 / modulus(1.0 + L_at_log(log_omega)); };
  auto s_half_abs = [&](double log_omega) {
    const std::complex<double> L = L_at_log(log_omega);
    return modulus(1.0 - L) / (2.0 * modulus(1.0 + L));
  };

  for (Eigen::Index k = 0; k + 1 < count; ++k) {
    const std::complex<double> L0 = loop_gain[k], L1 = loop_gain[k + 1];
    const double n0 = std::norm(L0), n1 = std::norm(L1);  // |L|^2: no log per sample
    // log ω of the interval's ends, only where something is refined (two logs per grid
    // interval were a tenth of an evaluation with margins).
    double a = 0.0, b = 0.0;
    auto bracket = [&] {
      a = std::log(omega_rad_s[k]);
      b = std::log(omega_rad_s[k + 1]);
    };
    if (std::isfinite(n0) && std::isfinite(n1) && n0 > 0.0 && n1 > 0.0 &&
        (n0 > 1.0) != (n1 > 1.0)) {
      bracket();
      const double x =
          BracketedRoot(log_magnitude, a, b, 0.5 * std::log(n0), 0.5 * std::log(n1), tol);
      const double omega = std::exp(x);
      const double pm = WrapDegrees(180.0 + std::arg(L_of(omega)) * 180.0 / kPi);
      if (!std::isfinite(margins.gain_crossover_rad_s) ||
          std::abs(pm) < std::abs(margins.phase_margin_deg)) {
        margins.phase_margin_deg = pm;
        margins.gain_crossover_rad_s = omega;
        margins.delay_margin_s = pm > 0.0 ? pm * kPi / 180.0 / omega : 0.0;
      }
    }
    // Phase crossover: counted once per interval (a, b], as the grid-only version does.
    const double i0 = L0.imag(), i1 = L1.imag();
    const bool crossing = std::isfinite(i0) && std::isfinite(i1) &&
                          (i1 == 0.0 || (i0 != 0.0 && (i0 > 0.0) != (i1 > 0.0)) ||
                           (k == 0 && i0 == 0.0));
    if (crossing && (L0.real() < 0.0 || L1.real() < 0.0)) {
      bracket();
      const double x = i1 == 0.0   ? b
                       : i0 == 0.0 ? a
                                   : BracketedRoot(normalized_imag, a, b, i0 / std::abs(L0),
                                                   i1 / std::abs(L1), tol);
      const std::complex<double> L = L_of(std::exp(x));
      if (L.real() < 0.0) {
        const double factor = 1.0 / std::abs(L);
        const double omega = std::exp(x);
        if (factor > 1.0 && factor < margins.gain_margin) {
          margins.gain_margin = factor;
          margins.phase_crossover_rad_s = omega;
        } else if (factor < 1.0 && factor > margins.lower_gain_margin) {
          margins.lower_gain_margin = factor;
          margins.lower_phase_crossover_rad_s = omega;
        }
      }
    }
  }
  margins.gain_margin_db = 20.0 * std::log10(margins.gain_margin);

  // Peaks: the largest local maxima of the samples, refined within their neighbours.
  static constexpr int kPeaksRefined = 6;
  // Up to kPeaksRefined local maxima of each peak function, largest first (insertion into a
  // tiny sorted list).
  struct Candidates {
    std::array<Eigen::Index, kPeaksRefined> index{};
    std::array<double, kPeaksRefined> value{};
    int found = 0;
    void Insert(Eigen::Index k, double v) {
      int position = found;
      while (position > 0 && value[position - 1] < v) --position;
      if (position >= kPeaksRefined) return;
      for (int j = std::min(found, kPeaksRefined - 1); j > position; --j) {
        value[j] = value[j - 1];
        index[j] = index[j - 1];
      }
      value[position] = v;
      index[position] = k;
      found = std::min(found + 1, kPeaksRefined);
    }
  };
  // Both peak functions' candidates in one pass and without a division per sample (two
  // passes with one each were a tenth of an evaluation with margins): with plus = |1 + L|² and
  // minus = |1 - L|², |S|² = 1/plus peaks where plus has a local minimum, and
  // |S - 1/2|² = minus/(4 plus) is compared by cross-multiplication (plus > 0).
  std::array<Candidates, 2> candidates;
  {
    auto plus_of = [&](Eigen::Index k) { return std::norm(1.0 + loop_gain[k]); };
    auto minus_of = [&](Eigen::Index k) { return std::norm(1.0 - loop_gain[k]); };
    double plus_previous = plus_of(0), minus_previous = minus_of(0);
    double plus = plus_previous, minus = minus_previous;
    for (Eigen::Index k = 0; k < count; ++k) {
      const bool last = k + 1 == count;
      const double plus_next = last ? kInfinity : plus_of(k + 1);
      const double minus_next = last ? 0.0 : minus_of(k + 1);
      if (plus <= plus_previous && plus <= plus_next) candidates[0].Insert(k, 1.0 / plus);
      if (minus * plus_previous >= minus_previous * plus &&
          (last || minus * plus_next >= minus_next * plus)) {
        candidates[1].Insert(k, minus / (4.0 * plus));
      }
      plus_previous = plus;
      minus_previous = minus;
      plus = plus_next;
      minus = minus_next;
    }
  }
  double peak_s = 0.0, peak_s_omega = omega_rad_s[0], peak_half = 0.0;
  // The last exact evaluation (with derivatives) of each |S| peak search, by candidate sample.
  // The peak of |S - 1/2| = |S| |1 - L| / 2 at the same sample lies within ~|d ln|1 - L|/dx| /
  // φ'' of the |S| peak (1e-5 in log ω on the margin peaks, against 1e-4 to 1e-2 for the
  // three-sample parabola): its search starts there, and its first point reuses that
  // evaluation (the same L, L', L'' give φ for either peak function), so it typically needs
  // one new evaluation instead of two to eight.
  struct Seed {
    Eigen::Index k = -1;
    double log_omega = 0.0, omega = 0.0;
    LoopGainDerivatives g;
  };
  std::array<Seed, kPeaksRefined> seeds{};
  for (int which = 0; which < 2; ++which) {
    // |S|^2 = 1/|1 + L|^2, |S - 1/2|^2 = |1 - L|^2 / (4 |1 + L|^2) at sample k.
    auto sample = [&](Eigen::Index k) {
      const std::complex<double> L = loop_gain[k];
      const double plus_k = std::norm(1.0 + L);
      return which == 0 ? 1.0 / plus_k : std::norm(1.0 - L) / (4.0 * plus_k);
    };
    const std::array<Eigen::Index, kPeaksRefined>& best_index = candidates[which].index;
    const std::array<double, kPeaksRefined>& best_value = candidates[which].value;
    const int found = candidates[which].found;
    double best = 0.0, best_omega = omega_rad_s[0];
    for (int j = 0; j < found; ++j) {
      // A local maximum below 0.9 of the largest sample cannot become the peak: a smooth peak
      // rises by O(spacing²) ~ 1e-4 between samples, and a lightly damped spike is sampled at
      // its inserted centre frequency, where it is within a few ζ² of its top. (Values are
      // squared here: 0.81.)
      if (best_value[j] < 0.81 * best_value[0]) break;
      const Eigen::Index k = best_index[j];
      const double lo = std::log(omega_rad_s[std::max<Eigen::Index>(k - 1, 0)]);
      const double hi = std::log(omega_rad_s[std::min<Eigen::Index>(k + 1, count - 1)]);
      double value = std::sqrt(best_value[j]);
      double x = std::log(omega_rad_s[k]);
      if (hi > lo) {
        // The neighbours' samples seed the search (NaN at the ends of the grid).
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const double f_lo = k > 0 ? std::sqrt(sample(k - 1)) : nan;
        const double f_hi = k + 1 < count ? std::sqrt(sample(k + 1)) : nan;
        double refined_value = 0.0, refined = x;
        bool newton = false;
        if (exact.has_derivatives()) {
          // Start at the vertex of the parabola through the three samples (in log ω) when it
          // lies inside the bracket: quadratic convergence then needs 2-3 steps.
          double start = x;
          if (k > 0 && k + 1 < count) {
            const double da = x - lo, db = x - hi;
            const double ga = value - f_lo, gb = value - f_hi;
            const double denominator = da * gb - db * ga;
            if (denominator != 0.0) {
              const double vertex = x - 0.5 * (da * da * gb - db * db * ga) / denominator;
              if (vertex > lo && vertex < hi) start = vertex;
            }
          }
          const Seed* seed = nullptr;
          if (which == 1) {
            for (const Seed& candidate : seeds) {
              if (candidate.k == k && candidate.log_omega > lo && candidate.log_omega < hi) {
                seed = &candidate;
              }
            }
            if (seed) start = seed->log_omega;
          }
          Seed last;
          newton = NewtonMaximum(
              [&](double log_omega) {
                if (seed && log_omega == seed->log_omega) {
                  return PeakFunctionAt(seed->g, seed->omega, which);
                }
                const double omega = std::exp(log_omega);
                last = Seed{k, log_omega, omega, exact.WithDerivatives(omega)};
                return PeakFunctionAt(last.g, omega, which);
              },
              lo, hi, start, tol, &refined, &refined_value);
          if (which == 0 && newton && last.k == k) seeds[j] = last;
        }
        if (!newton) {
          refined =
              which == 0
                  ? BracketedMaximum(s_abs, lo, hi, x, value, f_lo, f_hi, tol, &refined_value)
                  : BracketedMaximum(s_half_abs, lo, hi, x, value, f_lo, f_hi, tol,
                                     &refined_value);
        }
        if (refined_value > value) {
          value = refined_value;
          x = refined;
        }
      }
      if (value > best) {
        best = value;
        best_omega = std::exp(x);
      }
    }
    if (which == 0) {
      peak_s = best;
      peak_s_omega = best_omega;
    } else {
      peak_half = best;
    }
  }
  margins.peak_sensitivity = peak_s;
  margins.peak_sensitivity_rad_s = peak_s_omega;
  SetDiskMargins(peak_s, peak_half, margins);
  margins.message = "refined on the exact loop";
  return margins;
}

std::vector<double> LightlyDampedFrequencies(const Eigen::Ref<const Eigen::VectorXcd>& roots,
                                             double sample_time_s, double lo, double hi,
                                             const MarginOptions& options) {
  std::vector<double> out;
  for (Eigen::Index i = 0; i < roots.size(); ++i) {
    std::complex<double> s = roots[i];
    if (sample_time_s > 0.0) {
      if (std::abs(s) == 0.0) continue;
      s = std::log(s) / sample_time_s;
    }
    if (!(std::isfinite(s.real()) && std::isfinite(s.imag())) || s.imag() < 0.0) continue;
    const double omega = std::abs(s);
    if (omega <= 0.0) continue;
    const double zeta = -s.real() / omega;
    if (!(std::abs(zeta) < options.mode_damping_threshold)) continue;
    // Also the damped frequency, where a spike of |S| sits for a lightly damped pole.
    const double zeta_abs = std::max(std::abs(zeta), 1e-12);
    for (const double center : {omega, s.imag()}) {
      for (int k = -2; k <= 2; ++k) {
        const double w = center * (1.0 + k * zeta_abs);
        if (w > lo && w < hi) out.push_back(w);
      }
    }
  }
  return out;
}

Eigen::VectorXd MarginGridWithModes(const Eigen::Ref<const Eigen::VectorXd>& grid,
                                    const std::vector<double>& extra) {
  std::vector<double> sorted(extra);
  std::sort(sorted.begin(), sorted.end());
  Eigen::VectorXd out(grid.size() + static_cast<Eigen::Index>(sorted.size()));
  Eigen::Index i = 0, count = 0;
  std::size_t j = 0;
  auto push = [&](double w) {
    if (count == 0 || w > out[count - 1] * (1.0 + 1e-12)) out[count++] = w;
  };
  while (i < grid.size() || j < sorted.size()) {
    if (j >= sorted.size() || (i < grid.size() && grid[i] <= sorted[j])) {
      push(grid[i++]);
    } else {
      push(sorted[j++]);
    }
  }
  out.conservativeResize(count);
  return out;
}

Eigen::VectorXd MarginFrequencyGrid(const MarginOptions& options, double sample_time_s) {
  std::string error;
  Require(options.IsValid(&error), error);
  double hi = options.omega_max_rad_s;
  if (sample_time_s > 0.0) hi = std::min(hi, 0.999 * kPi / sample_time_s);
  Require(hi > options.omega_min_rad_s,
          "MarginFrequencyGrid: the Nyquist frequency is below omega_min_rad_s");
  return LogSpace(options.omega_min_rad_s, hi, options.num_points);
}

// The controller is small (0-4 states), so its response is evaluated in its own modal
// coordinates: C(s) = D + Σ_i (C v_i)(w_i' B)/(s - λ_i), O(n_c) per frequency, no allocation per
// frequency. An ill-conditioned eigenvector matrix (nearly defective A, e.g. repeated
// integrators) would make the modal sum inaccurate; then a direct complex solve is used.
ControllerFrequencyResponse::ControllerFrequencyResponse(const StateSpace& controller)
    : controller_(&controller) {
  if (!(controller.num_inputs() == 3 && controller.num_outputs() == 1)) {
    throw ContractError(
        "ControllerFrequencyResponse: controller must be [reference, position, velocity] -> u");
  }
  nc_ = controller.num_states();
  sample_time_s_ = controller.sample_time_s;
  dp_ = controller.D(0, 1);
  dv_ = controller.D(0, 2);
  if (nc_ == 0) return;
  constexpr double kMaxModalCondition = 1e8;  // loses at most ~8 of 16 digits in the modal sum
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eigen(controller.A.cast<std::complex<double>>());
  modal_ = eigen.info() == Eigen::Success;
  if (modal_) {
    const Eigen::MatrixXcd& V = eigen.eigenvectors();
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(V);
    const double smallest = svd.singularValues().minCoeff();
    modal_ = smallest > 0.0 && svd.singularValues().maxCoeff() / smallest < kMaxModalCondition;
    if (modal_) {
      lambda_ = eigen.eigenvalues();
      left_ = (controller.C.cast<std::complex<double>>() * V).transpose();
      right_ = V.partialPivLu().solve(controller.B.rightCols(2).cast<std::complex<double>>());
    }
  }
}

std::array<std::complex<double>, 2> ControllerFrequencyResponse::Evaluate(
    double omega_rad_s) const {
  return EvaluateAt(sample_time_s_ > 0.0 ? std::polar(1.0, omega_rad_s * sample_time_s_)
                                         : std::complex<double>(0.0, omega_rad_s));
}

std::array<std::complex<double>, 2> ControllerFrequencyResponse::EvaluateAt(
    std::complex<double> s) const {
  std::complex<double> cp = dp_, cv = dv_;
  if (nc_ == 0) return {cp, cv};
  if (modal_) {
    for (Eigen::Index i = 0; i < nc_; ++i) {
      const std::complex<double> g = left_[i] * ComplexReciprocal(s - lambda_[i]);
      cp += g * right_(i, 0);
      cv += g * right_(i, 1);
    }
    return {cp, cv};
  }
  const StateSpace& c = *controller_;
  const Eigen::MatrixXcd M =
      s * Eigen::MatrixXcd::Identity(nc_, nc_) - c.A.cast<std::complex<double>>();
  const Eigen::MatrixXcd X = M.partialPivLu().solve(c.B.rightCols(2).cast<std::complex<double>>());
  const Eigen::RowVector2cd gain = c.C.cast<std::complex<double>>() * X;
  return {cp + gain[0], cv + gain[1]};
}

std::array<std::array<std::complex<double>, 3>, 2>
ControllerFrequencyResponse::EvaluateWithDerivativesAt(std::complex<double> s) const {
  std::array<std::array<std::complex<double>, 3>, 2> out{};
  out[0][0] = dp_;
  out[1][0] = dv_;
  if (nc_ == 0) return out;
  if (modal_) {
    // d/ds 1/(s - λ) = -1/(s - λ)², d²/ds² = 2/(s - λ)³.
    for (Eigen::Index i = 0; i < nc_; ++i) {
      const std::complex<double> r = ComplexReciprocal(s - lambda_[i]);
      const std::complex<double> g = left_[i] * r, g1 = -g * r, g2 = -2.0 * g1 * r;
      for (int k = 0; k < 2; ++k) {
        out[k][0] += g * right_(i, k);
        out[k][1] += g1 * right_(i, k);
        out[k][2] += g2 * right_(i, k);
      }
    }
    return out;
  }
  const StateSpace& c = *controller_;
  const Eigen::MatrixXcd M =
      s * Eigen::MatrixXcd::Identity(nc_, nc_) - c.A.cast<std::complex<double>>();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
  const Eigen::MatrixXcd X = lu.solve(c.B.rightCols(2).cast<std::complex<double>>());
  const Eigen::MatrixXcd X1 = -lu.solve(X);
  const Eigen::MatrixXcd X2 = -2.0 * lu.solve(X1);
  const Eigen::RowVectorXcd row = c.C.cast<std::complex<double>>();
  for (int k = 0; k < 2; ++k) {
    out[k][0] += (row * X.col(k))(0);
    out[k][1] = (row * X1.col(k))(0);
    out[k][2] = (row * X2.col(k))(0);
  }
  return out;
}

Eigen::VectorXcd LoopGainFromPlantResponse(const StateSpace& controller,
                                           const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                           const Eigen::Ref<const Eigen::VectorXcd>& Pp,
                                           const Eigen::Ref<const Eigen::VectorXcd>& Pv) {
  const Eigen::Index count = omega_rad_s.size();
  if (Pp.size() != count || Pv.size() != count) {
    throw ContractError(
        "LoopGainFromPlantResponse: plant responses and frequencies differ in length");
  }
  const ControllerFrequencyResponse response(controller);
  Eigen::VectorXcd L(count);
  for (Eigen::Index k = 0; k < count; ++k) {
    const auto c = response.Evaluate(omega_rad_s[k]);
    L[k] = -(c[0] * Pp[k] + c[1] * Pv[k]);
  }
  return L;
}

Eigen::VectorXcd LoopGainAtPlantInput(const StateSpace& plant, const StateSpace& controller,
                                      const FeedbackSignals& signals,
                                      const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s) {
  std::string error;
  Require(plant.IsValid(&error), "LoopGainAtPlantInput: plant: " + error);
  Require(!plant.is_discrete(), "LoopGainAtPlantInput: the plant must be continuous");
  Require(controller.IsValid(&error), "LoopGainAtPlantInput: controller: " + error);
  const PlantPorts ports = ResolvePlantPorts(plant, signals);
  const StateSpace sampled_plant =
      controller.is_discrete() ? DiscretizeZeroOrderHold(plant, controller.sample_time_s) : plant;
  const StateSpace measured = sampled_plant.Subsystem(
      {ports.position_output, ports.velocity_output}, {ports.command_input});
  const FrequencyResponseEvaluator plant_response(measured);
  const Eigen::VectorXcd Pp = plant_response.Evaluate(omega_rad_s, 0, 0);
  const Eigen::VectorXcd Pv = plant_response.Evaluate(omega_rad_s, 1, 0);
  return LoopGainFromPlantResponse(controller, omega_rad_s, Pp, Pv);
}

std::complex<double> PlantControllerLoopGain::operator()(double omega) const {
  // One point for both when they are sampled alike (the sampled-data loop, or both continuous):
  // e^{jωT} costs a sincos, 10 % of an evaluation with margins when computed twice.
  std::array<std::complex<double>, 2> c, p;
  if (controller_.sample_time_s() == plant_.sample_time_s()) {
    const double T = plant_.sample_time_s();
    const std::complex<double> point =
        T > 0.0 ? std::polar(1.0, omega * T) : std::complex<double>(0.0, omega);
    c = controller_.EvaluateAt(point);
    p = plant_.EvaluatePairAt(point, 0, 1);  // one resolvent for both outputs
  } else {
    c = controller_.Evaluate(omega);
    p = plant_.EvaluatePair(omega, 0, 1);
  }
  return -(c[0] * p[0] + c[1] * p[1]);
}

LoopGainDerivatives LoopGainFunction::WithDerivatives(double) const {
  throw ContractError("LoopGainFunction::WithDerivatives: this loop gain has no derivatives");
}

namespace {

// f(ω), df/dω, d²f/dω² from f and its derivatives with respect to the evaluation point p:
// p = jω (T = 0) or p = e^{jωT}.
std::array<std::complex<double>, 3> ToFrequencyDerivatives(
    const std::array<std::complex<double>, 3>& f, std::complex<double> point, double T) {
  const std::complex<double> j(0.0, 1.0);
  if (T > 0.0) {
    // dp/dω = jT p, d²p/dω² = -T² p.
    return {f[0], j * T * point * f[1], -T * T * (point * point * f[2] + point * f[1])};
  }
  return {f[0], j * f[1], -f[2]};
}

// (-(a b + c d)) and its first two derivatives from those of the factors (same variable).
LoopGainDerivatives NegatedProductSum(const std::array<std::complex<double>, 3>& a,
                                      const std::array<std::complex<double>, 3>& b,
                                      const std::array<std::complex<double>, 3>& c,
                                      const std::array<std::complex<double>, 3>& d) {
  return {-(a[0] * b[0] + c[0] * d[0]), -(a[1] * b[0] + a[0] * b[1] + c[1] * d[0] + c[0] * d[1]),
          -(a[2] * b[0] + 2.0 * a[1] * b[1] + a[0] * b[2] + c[2] * d[0] + 2.0 * c[1] * d[1] +
            c[0] * d[2])};
}

}  // namespace

LoopGainDerivatives PlantControllerLoopGain::WithDerivatives(double omega) const {
  const double Tc = controller_.sample_time_s(), Tp = plant_.sample_time_s();
  auto point_of = [omega](double T) {
    return T > 0.0 ? std::polar(1.0, omega * T) : std::complex<double>(0.0, omega);
  };
  if (Tc == Tp) {
    // Product rule in the common point variable, then one chain rule to ω.
    const std::complex<double> point = point_of(Tp);
    const auto c = controller_.EvaluateWithDerivativesAt(point);
    const auto p = plant_.EvaluatePairWithDerivativesAt(point, 0, 1);
    const LoopGainDerivatives in_point = NegatedProductSum(c[0], p[0], c[1], p[1]);
    const auto w = ToFrequencyDerivatives({in_point.value, in_point.first, in_point.second},
                                          point, Tp);
    return {w[0], w[1], w[2]};
  }
  const std::complex<double> pc = point_of(Tc), pp = point_of(Tp);
  const auto c = controller_.EvaluateWithDerivativesAt(pc);
  const auto p = plant_.EvaluatePairWithDerivativesAt(pp, 0, 1);
  return NegatedProductSum(ToFrequencyDerivatives(c[0], pc, Tc), ToFrequencyDerivatives(p[0], pp, Tp),
                           ToFrequencyDerivatives(c[1], pc, Tc), ToFrequencyDerivatives(p[1], pp, Tp));
}

LoopMargins ComputeLoopMargins(const StateSpace& plant, const StateSpace& controller,
                               const FeedbackSignals& signals, const MarginOptions& options) {
  const ClosedLoop loop = CloseLoop(plant, controller, signals);
  const PlantPorts ports = ResolvePlantPorts(plant, signals);
  const double T = controller.sample_time_s;
  const StateSpace sampled = T > 0.0 ? DiscretizeZeroOrderHold(plant, T) : plant;
  Eigen::MatrixXd C(2, sampled.num_states());
  C.row(0) = sampled.C.row(ports.position_output);
  C.row(1) = sampled.C.row(ports.velocity_output);
  const BlockDiagonalFrequencyResponse response(sampled.A, sampled.B.col(ports.command_input), C, T);
  const Eigen::VectorXd base = MarginFrequencyGrid(options, T);
  const double lo = base[0], hi = base[base.size() - 1];
  std::vector<double> extra =
      LightlyDampedFrequencies(response.eigenvalues(), T, lo, hi, options);
  const std::vector<double> closed = LightlyDampedFrequencies(loop.poles, T, lo, hi, options);
  extra.insert(extra.end(), closed.begin(), closed.end());
  const Eigen::VectorXd omega = MarginGridWithModes(base, extra);
  const ControllerFrequencyResponse controller_response(controller);
  const PlantControllerLoopGain exact(response, controller_response);
  Eigen::VectorXcd L(omega.size());
  for (Eigen::Index k = 0; k < omega.size(); ++k) L[k] = exact(omega[k]);
  LoopMargins margins = ComputeMarginsRefined(omega, L, exact, loop.stability, options);
  margins.message += "; " + loop.message;
  return margins;
}

}  // namespace frlq
