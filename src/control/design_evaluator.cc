#include "control/design_evaluator.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <variant>

#include "core/input_error.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/simulation.h"

namespace frlq {
namespace {

// The real modal form x = V x_m is used only if V is well conditioned: each step then loses at
// most log10(cond) digits once (in b_m = V^-1 b and c_m = c V), never accumulating.
constexpr double kMaxModalCondition = 1e8;
// Relative size of an off-block entry of the pseudo-eigenvalue matrix treated as zero.
constexpr double kBlockTolerance = 1e-12;

std::complex<double> EvaluationPoint(double omega_rad_s, double sample_time_s) {
  return sample_time_s > 0.0 ? std::exp(std::complex<double>(0.0, omega_rad_s * sample_time_s))
                             : std::complex<double>(0.0, omega_rad_s);
}

// C(s) [r, y_p, y_v] -> u at one point, by a direct solve (controllers have 0-4 states).
Eigen::RowVector3cd ControllerResponseAt(const StateSpace& controller, std::complex<double> s) {
  const Eigen::Index nc = controller.num_states();
  Eigen::RowVector3cd response = controller.D.row(0).cast<std::complex<double>>();
  if (nc == 0) return response;
  const Eigen::MatrixXcd M =
      s * Eigen::MatrixXcd::Identity(nc, nc) - controller.A.cast<std::complex<double>>();
  const Eigen::MatrixXcd X = M.partialPivLu().solve(controller.B.cast<std::complex<double>>());
  response += controller.C.row(0).cast<std::complex<double>>() * X;
  return response;
}

}  // namespace

const char* ToString(ControllerImplementation implementation) {
  switch (implementation) {
    case ControllerImplementation::kSampledData:
      return "sampled_data";
    case ControllerImplementation::kContinuous:
      return "continuous";
  }
  return "unknown";
}

const char* ToString(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::kSpecMet:
      return "spec_met";
    case EvaluationStatus::kSpecNotMet:
      return "spec_not_met";
    case EvaluationStatus::kSynthesisFailed:
      return "synthesis_failed";
    case EvaluationStatus::kUnstable:
      return "unstable";
  }
  return "unknown";
}

bool EvaluationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& constraint) {
    if (error) {
      std::ostringstream text;
      text << "EvaluationOptions." << field << " = " << value << ": " << constraint;
      *error = text.str();
    }
    return false;
  };
  if (!signals.IsValid(error)) return false;
  if (!(servo_rate_hz > 0.0 && std::isfinite(servo_rate_hz))) {
    return fail("servo_rate_hz", servo_rate_hz, "must be finite and > 0");
  }
  if (!(horizon_s > 0.0 && std::isfinite(horizon_s) && horizon_s * servo_rate_hz >= 1.0)) {
    return fail("horizon_s", horizon_s, "must be finite and at least one servo period");
  }
  if (!(disturbance_frequency_rad_s > 0.0 && std::isfinite(disturbance_frequency_rad_s))) {
    return fail("disturbance_frequency_rad_s", disturbance_frequency_rad_s,
                "must be finite and > 0");
  }
  if (implementation == ControllerImplementation::kSampledData &&
      disturbance_frequency_rad_s * (1.0 / servo_rate_hz) >= std::numbers::pi) {
    return fail("disturbance_frequency_rad_s", disturbance_frequency_rad_s,
                "must be below the Nyquist frequency pi * servo_rate_hz");
  }
  if (!(position_disturbance_amplitude_m >= 0.0 &&
        std::isfinite(position_disturbance_amplitude_m))) {
    return fail("position_disturbance_amplitude_m", position_disturbance_amplitude_m,
                "must be finite and >= 0");
  }
  if (!(forward_disturbance_amplitude >= 0.0 && std::isfinite(forward_disturbance_amplitude))) {
    return fail("forward_disturbance_amplitude", forward_disturbance_amplitude,
                "must be finite and >= 0");
  }
  if (compute_margins && !margins.IsValid(error)) return false;
  if (!synthesis.IsValid(error)) return false;
  if (!closed_loop.IsValid(error)) return false;
  return true;
}

std::string DesignEvaluation::BriefReport() const {
  std::ostringstream text;
  text.precision(4);
  text << controller_kind << ": " << ToString(status);
  if (evaluated()) {
    text << ", settling "
         << (step.settling_time_absolute_s ? std::to_string(*step.settling_time_absolute_s) + " s"
                                           : std::string("none"))
         << ", overshoot " << 100.0 * step.overshoot_fraction << " %, sse "
         << step.steady_state_error << " m, peak |u| " << step.peak_input;
    if (std::isfinite(position_disturbance_response_counts)) {
      text << ", feedback-disturbance response " << position_disturbance_response_counts
           << " counts";
    }
    if (margins) text << "; " << margins->BriefReport();
  } else {
    text << ": " << message;
  }
  return text.str();
}

StateSpace MakeMeasuredDesignPlant(const StateSpace& design_model) {
  std::string error;
  Require(design_model.IsValid(&error), "MakeMeasuredDesignPlant: " + error);
  const Eigen::Index n = design_model.num_states();
  StateSpace plant =
      MakeStateSpace(design_model.A, design_model.B, Eigen::MatrixXd::Identity(n, n));
  plant.state_names = design_model.state_names;
  plant.output_names = design_model.state_names;
  plant.input_names = design_model.input_names.empty() ? std::vector<std::string>{"command"}
                                                       : design_model.input_names;
  Require(static_cast<Eigen::Index>(plant.output_names.size()) == n,
          "MakeMeasuredDesignPlant: the design model needs state names (they name the outputs)");
  return plant;
}

DesignEvaluator::DesignEvaluator(const StateSpace& plant, const StateSpace& design_model,
                                 const Spec& spec, const EvaluationOptions& options)
    : plant_(plant), design_model_(design_model), spec_(spec), options_(options) {
  std::string error;
  Require(options_.IsValid(&error), "DesignEvaluator: " + error);
  Require(spec_.IsValid(&error), "DesignEvaluator: spec: " + error);
  Require(plant_.IsValid(&error), "DesignEvaluator: plant: " + error);
  Require(!plant_.is_discrete(), "DesignEvaluator: the plant must be continuous");
  Require(design_model_.IsValid(&error), "DesignEvaluator: design model: " + error);
  ports_ = ResolvePlantPorts(plant_, options_.signals);
  Require(plant_.D(ports_.performance_output, ports_.command_input) == 0.0 &&
              plant_.D(ports_.position_output, ports_.command_input) == 0.0 &&
              plant_.D(ports_.velocity_output, ports_.command_input) == 0.0,
          "DesignEvaluator: the plant outputs used must have no feedthrough (D = 0)");

  sample_time_s_ = 1.0 / options_.servo_rate_hz;
  num_samples_ =
      static_cast<Eigen::Index>(std::floor(options_.horizon_s / sample_time_s_ + 1e-9)) + 1;
  metrics_options_.absolute_band = spec_.settling_band_m;

  // ZOH plant at the servo period, reduced to the three rows and one column used.
  sampled_plant_ = DiscretizeZeroOrderHold(plant_, sample_time_s_);
  const Eigen::MatrixXd& Ad = sampled_plant_.A;
  const Eigen::VectorXd bd = sampled_plant_.B.col(ports_.command_input);
  const Eigen::RowVectorXd cp = sampled_plant_.C.row(ports_.position_output);
  const Eigen::RowVectorXd cv = sampled_plant_.C.row(ports_.velocity_output);
  const Eigen::RowVectorXd cz = sampled_plant_.C.row(ports_.performance_output);

  // Real modal form: Ad = V D V^-1 with D block diagonal (1×1 real, 2×2 [a b; -b a] blocks),
  // Eigen's pseudo-eigendecomposition. One step is then O(n) multiply-adds.
  const Eigen::Index n = Ad.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(Ad);
  modal_ = false;
  if (eigen.info() == Eigen::Success && n > 0) {
    const Eigen::MatrixXd V = eigen.pseudoEigenvectors();
    const Eigen::MatrixXd D = eigen.pseudoEigenvalueMatrix();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V);
    const double smallest = svd.singularValues().minCoeff();
    const bool conditioned =
        smallest > 0.0 && svd.singularValues().maxCoeff() / smallest < kMaxModalCondition;
    if (conditioned) {
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(V);
      const double reconstruction = (V * D * lu.solve(Eigen::MatrixXd::Identity(n, n)) - Ad).norm();
      if (reconstruction <= 1e-9 * std::max(1.0, Ad.norm())) {
        modal_ = true;
        Ad_ = D;
        b_ = lu.solve(bd);
        cp_ = cp * V;
        cv_ = cv * V;
        cz_ = cz * V;
        block_size_.clear();
        for (Eigen::Index i = 0; i < n;) {
          const bool pair =
              i + 1 < n && std::abs(D(i + 1, i)) > kBlockTolerance * std::abs(D(i, i)) + 0.0;
          block_size_.push_back(pair ? 2 : 1);
          i += pair ? 2 : 1;
        }
      }
    }
  }
  if (!modal_) {
    Ad_ = Ad;
    b_ = bd;
    cp_ = cp;
    cv_ = cv;
    cz_ = cz;
  }

  // Frequency responses of the plant as the controller sees it.
  const bool sampled = options_.implementation == ControllerImplementation::kSampledData;
  const StateSpace& response_plant = sampled ? sampled_plant_ : plant_;
  const StateSpace measured = response_plant.Subsystem(
      {ports_.position_output, ports_.velocity_output, ports_.performance_output},
      {ports_.command_input});
  const FrequencyResponseEvaluator response(measured);
  const Eigen::MatrixXcd at_disturbance = response.Evaluate(options_.disturbance_frequency_rad_s);
  disturbance_Pp_ = at_disturbance(0, 0);
  disturbance_Pv_ = at_disturbance(1, 0);
  disturbance_Pz_ = at_disturbance(2, 0);
  if (options_.compute_margins) {
    margin_grid_ = MarginFrequencyGrid(options_.margins, sampled ? sample_time_s_ : 0.0);
    margin_Pp_ = response.Evaluate(margin_grid_, 0, 0);
    margin_Pv_ = response.Evaluate(margin_grid_, 1, 0);
  }
}

DesignEvaluation DesignEvaluator::Evaluate(const FrlqWeights& weights) const {
  DesignEvaluation result;
  result.controller_kind = "frlq";
  result.weights = weights;
  const FrlqSynthesis synthesis = SynthesizeFrlq(design_model_, weights, options_.synthesis);
  if (!synthesis.ok()) {
    result.status = EvaluationStatus::kSynthesisFailed;
    result.message = std::string(ToString(synthesis.status)) + ": " + synthesis.message;
    return result;
  }
  result.K = synthesis.K;
  Fill(result, synthesis.controller);
  return result;
}

DesignEvaluation DesignEvaluator::EvaluatePd(double kp_per_m, double kd_per_m_s) const {
  DesignEvaluation result;
  result.controller_kind = "pd";
  result.pd = PdGains{kp_per_m, kd_per_m_s};
  std::string error;
  if (!result.pd.IsValid(&error)) {
    result.status = EvaluationStatus::kSynthesisFailed;
    result.message = "invalid PD gains: " + error;
    return result;
  }
  result.K = Eigen::RowVector2d(kp_per_m, kd_per_m_s);
  Fill(result, MakePdController(result.pd));
  return result;
}

DesignEvaluation DesignEvaluator::EvaluateController(const StateSpace& continuous_controller,
                                                     const std::string& kind) const {
  DesignEvaluation result;
  result.controller_kind = kind;
  Fill(result, continuous_controller);
  return result;
}

// The sampled-data loop, step by step. With the plant in modal coordinates x (n states, blocks
// of 1 or 2) and the controller (Ac, Bc, Cc, Dc) at the same period:
//   y_p = cp x, y_v = cv x, y_z = cz x            (outputs at t_k, before the update)
//   u   = Cc xc + Dc [r; y_p; y_v]                (computed at the interrupt, held over T)
//   xc+ = Ac xc + Bc [r; y_p; y_v],   x+ = D x + b u
// which is exactly CloseLoopWithPlant's discrete loop, without forming it.
void DesignEvaluator::Fill(DesignEvaluation& result,
                           const StateSpace& continuous_controller) const {
  const bool sampled = options_.implementation == ControllerImplementation::kSampledData;
  result.controller = continuous_controller;
  const StateSpace controller =
      sampled ? DiscretizeController(continuous_controller, options_.servo_rate_hz,
                                     options_.discretization)
              : continuous_controller;
  const Eigen::Index n = Ad_.rows();
  const Eigen::Index nc = controller.num_states();
  const double T = sample_time_s_;
  const Eigen::Index N = num_samples_;
  const double r = spec_.travel_m;

  // ---- stability: eigenvalues of the closed loop ----
  Eigen::VectorXcd poles;
  if (sampled) {
    const double dp = controller.D(0, 1), dv = controller.D(0, 2);
    Eigen::MatrixXd Acl(n + nc, n + nc);
    Acl.topLeftCorner(n, n) = Ad_ + b_ * (dp * cp_ + dv * cv_);
    Acl.topRightCorner(n, nc) = b_ * controller.C.row(0);
    Acl.bottomLeftCorner(nc, n) = controller.B.col(1) * cp_ + controller.B.col(2) * cv_;
    Acl.bottomRightCorner(nc, nc) = controller.A;
    poles = Eigen::EigenSolver<Eigen::MatrixXd>(Acl, false).eigenvalues();
  } else {
    poles = CloseLoop(plant_, controller, options_.signals, options_.closed_loop).poles;
  }
  const PoleClassification classification =
      ClassifyPoles(poles, sampled ? T : 0.0, options_.closed_loop.stability_tolerance);
  result.stability = classification.stability;
  result.spectral_abscissa = classification.spectral_abscissa;
  if (options_.record_poles) result.closed_loop_poles = poles;
  if (classification.stability != LoopStability::kStable) {
    result.status = EvaluationStatus::kUnstable;
    result.message = "closed loop " + classification.message;
    return;
  }

  // ---- step response ----
  Eigen::VectorXd time(N), y(N), u(N);
  if (sampled) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n), x_next(n);
    Eigen::VectorXd xc = Eigen::VectorXd::Zero(nc), xc_next(nc);
    const Eigen::MatrixXd& Ac = controller.A;
    const Eigen::MatrixXd& Bc = controller.B;
    const Eigen::RowVectorXd Cc = controller.C.row(0);
    const double dr = controller.D(0, 0), dp = controller.D(0, 1), dv = controller.D(0, 2);
    const Eigen::VectorXd bcr = Bc.col(0) * r;
    const double* D = Ad_.data();
    const Eigen::Index ld = Ad_.rows();
    for (Eigen::Index k = 0; k < N; ++k) {
      const double yp = cp_.dot(x), yv = cv_.dot(x);
      const double uk = (nc ? Cc.dot(xc) : 0.0) + dr * r + dp * yp + dv * yv;
      time[k] = k * T;
      y[k] = cz_.dot(x);
      u[k] = uk;
      if (nc) {
        xc_next.noalias() = Ac * xc;
        xc_next += bcr + Bc.col(1) * yp + Bc.col(2) * yv;
        xc.swap(xc_next);
      }
      if (modal_) {
        Eigen::Index i = 0;
        for (const int size : block_size_) {
          if (size == 1) {
            x[i] = D[i + i * ld] * x[i] + b_[i] * uk;
            i += 1;
          } else {
            const double x0 = x[i], x1 = x[i + 1];
            x[i] = D[i + i * ld] * x0 + D[i + (i + 1) * ld] * x1 + b_[i] * uk;
            x[i + 1] = D[i + 1 + i * ld] * x0 + D[i + 1 + (i + 1) * ld] * x1 + b_[i + 1] * uk;
            i += 2;
          }
        }
      } else {
        x_next.noalias() = Ad_ * x;
        x_next += b_ * uk;
        x.swap(x_next);
      }
    }
  } else {
    const ClosedLoop loop = CloseLoop(plant_, controller, options_.signals, options_.closed_loop);
    const SimulationResult sim =
        SimulateStep(loop.system, r, (N - 1) * T, T, ClosedLoopPorts::kReference);
    time = sim.time_s.head(N);
    y = sim.outputs.row(ClosedLoopPorts::kPosition).head(N).transpose();
    u = sim.outputs.row(ClosedLoopPorts::kCommand).head(N).transpose();
  }
  result.step = ComputeStepMetrics(time, y, r, u, metrics_options_);
  if (options_.record_time_series) {
    result.time_s = time;
    result.position_m = y;
    result.command = u;
  }

  // ---- spec ----
  result.spec.settled_in_time = result.step.settling_time_absolute_s.has_value() &&
                                *result.step.settling_time_absolute_s <= spec_.settling_time_s;
  result.spec.overshoot_ok = result.step.overshoot_fraction <= spec_.overshoot_fraction_max;
  result.spec.steady_state_ok = result.step.steady_state_error <= spec_.steady_state_error_max_m;
  result.spec.command_limit_ok =
      !spec_.command_limit_v.has_value() || result.step.peak_input <= *spec_.command_limit_v;
  result.status = result.spec.met() ? EvaluationStatus::kSpecMet : EvaluationStatus::kSpecNotMet;

  // ---- disturbance amplitudes (closed-loop response at the disturbance frequency) ----
  // u = C_p (P_p u + d_p) + C_v P_v u + d_u  =>  u = (C_p d_p + d_u)/(1 - C_p P_p - C_v P_v),
  // y_z = P_z u. In steady state a sinusoid of amplitude A gives |y_z/d|·A (sampled loop: at
  // the sample instants, with the plant and controller at z = e^{jωT}).
  const std::complex<double> s =
      EvaluationPoint(options_.disturbance_frequency_rad_s, sampled ? T : 0.0);
  const Eigen::RowVector3cd C = ControllerResponseAt(controller, s);
  const std::complex<double> return_difference =
      1.0 - C[1] * disturbance_Pp_ - C[2] * disturbance_Pv_;
  if (options_.position_disturbance_amplitude_m > 0.0) {
    result.position_disturbance_response_m = std::abs(disturbance_Pz_ * C[1] / return_difference) *
                                             options_.position_disturbance_amplitude_m;
    result.position_disturbance_response_counts =
        result.position_disturbance_response_m * spec_.counts_per_metre;
  }
  if (options_.forward_disturbance_amplitude > 0.0) {
    result.forward_disturbance_response_m =
        std::abs(disturbance_Pz_ / return_difference) * options_.forward_disturbance_amplitude;
    result.forward_disturbance_response_counts =
        result.forward_disturbance_response_m * spec_.counts_per_metre;
  }

  // ---- margins ----
  if (options_.compute_margins) {
    const Eigen::VectorXcd L =
        LoopGainFromPlantResponse(controller, margin_grid_, margin_Pp_, margin_Pv_);
    result.margins = ComputeMarginsFromResponse(margin_grid_, L, result.stability);
  }
  // Margin minima of the spec: not computed counts as not met (no verdict on a requirement that
  // was not checked).
  if (spec_.phase_margin_deg_min) {
    result.spec.phase_margin_ok =
        result.margins && result.margins->phase_margin_deg >= *spec_.phase_margin_deg_min;
  }
  if (spec_.gain_margin_db_min) {
    result.spec.gain_margin_ok =
        result.margins && result.margins->gain_margin_db >= *spec_.gain_margin_db_min;
  }
  result.status = result.spec.met() ? EvaluationStatus::kSpecMet : EvaluationStatus::kSpecNotMet;
  std::ostringstream text;
  text << "closed loop " << classification.message;
  if (!result.spec.met()) {
    text << "; spec not met:";
    if (!result.spec.settled_in_time) text << " settling";
    if (!result.spec.overshoot_ok) text << " overshoot";
    if (!result.spec.steady_state_ok) text << " steady_state_error";
    if (!result.spec.command_limit_ok) text << " command_limit";
    if (!result.spec.phase_margin_ok) text << " phase_margin";
    if (!result.spec.gain_margin_ok) text << " gain_margin";
  }
  result.message = text.str();
}

}  // namespace frlq
