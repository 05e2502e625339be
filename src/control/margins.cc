#include "control/margins.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/input_error.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"

namespace frlq {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double WrapDegrees(double degrees) {
  // To (-180, 180].
  double wrapped = std::fmod(degrees + 180.0, 360.0);
  if (wrapped <= 0.0) wrapped += 360.0;
  return wrapped - 180.0;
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
// coordinates: C(s) = D + Σ_i (C v_i)(w_i' B)/(s - λ_i), O(n_c) per frequency, no allocation in
// the loop. An ill-conditioned eigenvector matrix (nearly defective A, e.g. repeated
// integrators) would make the modal sum inaccurate; then a direct complex solve is used.
Eigen::VectorXcd LoopGainFromPlantResponse(const StateSpace& controller,
                                           const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                           const Eigen::Ref<const Eigen::VectorXcd>& Pp,
                                           const Eigen::Ref<const Eigen::VectorXcd>& Pv) {
  Require(controller.num_inputs() == 3 && controller.num_outputs() == 1,
          "LoopGainFromPlantResponse: controller must be [reference, position, velocity] -> u");
  const Eigen::Index count = omega_rad_s.size();
  Require(Pp.size() == count && Pv.size() == count,
          "LoopGainFromPlantResponse: plant responses and frequencies differ in length");
  const Eigen::Index nc = controller.num_states();
  const double T = controller.sample_time_s;
  auto point = [T](double omega) {
    return T > 0.0 ? std::exp(std::complex<double>(0.0, omega * T))
                   : std::complex<double>(0.0, omega);
  };
  Eigen::VectorXcd L(count);
  const std::complex<double> dp = controller.D(0, 1), dv = controller.D(0, 2);
  if (nc == 0) {
    for (Eigen::Index k = 0; k < count; ++k) L[k] = -(dp * Pp[k] + dv * Pv[k]);
    return L;
  }
  constexpr double kMaxModalCondition = 1e8;  // loses at most ~8 of 16 digits in the modal sum
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eigen(controller.A.cast<std::complex<double>>());
  bool modal = eigen.info() == Eigen::Success;
  Eigen::VectorXcd lambda, left;
  Eigen::MatrixXcd right;
  if (modal) {
    const Eigen::MatrixXcd& V = eigen.eigenvectors();
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(V);
    const double smallest = svd.singularValues().minCoeff();
    modal = smallest > 0.0 && svd.singularValues().maxCoeff() / smallest < kMaxModalCondition;
    if (modal) {
      lambda = eigen.eigenvalues();
      left = (controller.C.cast<std::complex<double>>() * V).transpose();
      right = V.partialPivLu().solve(controller.B.rightCols(2).cast<std::complex<double>>());
    }
  }
  if (modal) {
    for (Eigen::Index k = 0; k < count; ++k) {
      const std::complex<double> s = point(omega_rad_s[k]);
      std::complex<double> cp = dp, cv = dv;
      for (Eigen::Index i = 0; i < nc; ++i) {
        const std::complex<double> g = left[i] / (s - lambda[i]);
        cp += g * right(i, 0);
        cv += g * right(i, 1);
      }
      L[k] = -(cp * Pp[k] + cv * Pv[k]);
    }
    return L;
  }
  const Eigen::MatrixXcd A = controller.A.cast<std::complex<double>>();
  const Eigen::MatrixXcd B = controller.B.rightCols(2).cast<std::complex<double>>();
  const Eigen::RowVectorXcd C = controller.C.cast<std::complex<double>>();
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(nc, nc);
  for (Eigen::Index k = 0; k < count; ++k) {
    const Eigen::MatrixXcd X = (point(omega_rad_s[k]) * I - A).partialPivLu().solve(B);
    const Eigen::RowVector2cd c = C * X;
    L[k] = -((dp + c[0]) * Pp[k] + (dv + c[1]) * Pv[k]);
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

LoopMargins ComputeLoopMargins(const StateSpace& plant, const StateSpace& controller,
                               const FeedbackSignals& signals, const MarginOptions& options) {
  const ClosedLoop loop = CloseLoop(plant, controller, signals);
  const Eigen::VectorXd omega = MarginFrequencyGrid(options, controller.sample_time_s);
  const Eigen::VectorXcd L = LoopGainAtPlantInput(plant, controller, signals, omega);
  LoopMargins margins = ComputeMarginsFromResponse(omega, L, loop.stability);
  margins.message += "; " + loop.message;
  return margins;
}

}  // namespace frlq
