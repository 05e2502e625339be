#include "control/design_evaluator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <variant>

#include "core/checked_conversion.h"
#include "core/count_limits.h"
#include "core/input_error.h"
#include "linear/complex_reciprocal.h"
#include "linear/discretization.h"
#include "linear/frequency_response.h"
#include "linear/real_eigenvalues.h"
#include "linear/simulation.h"
#include "linear/step_metrics.h"
#include "linear/uniform_step_metrics.h"

namespace frlq {
namespace {

std::complex<double> EvaluationPoint(double omega_rad_s, double sample_time_s) {
  return sample_time_s > 0.0 ? std::exp(std::complex<double>(0.0, omega_rad_s * sample_time_s))
                             : std::complex<double>(0.0, omega_rad_s);
}

// C(s) [r, y_p, y_v] -> u at one point, by a direct solve (controllers have 0-4 states).
constexpr int kSmallController = 8;
Eigen::RowVector3cd ControllerResponseAt(const StateSpace& controller, std::complex<double> s) {
  const Eigen::Index nc = controller.num_states();
  Eigen::RowVector3cd response = controller.D.row(0).cast<std::complex<double>>();
  if (nc == 0) return response;
  if (nc <= kSmallController) {  // fixed capacity: no allocation on the usual path
    using Small = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, 0,
                                kSmallController, kSmallController>;
    using SmallB = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, 3, 0, kSmallController, 3>;
    const Small M = s * Small::Identity(nc, nc) - controller.A.cast<std::complex<double>>();
    const SmallB X = M.partialPivLu().solve(SmallB(controller.B.cast<std::complex<double>>()));
    response += controller.C.row(0).cast<std::complex<double>>() * X;
    return response;
  }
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
  if (!(horizon_s * servo_rate_hz < static_cast<double>(kMaxTimeSamples))) {
    return fail("horizon_s", horizon_s,
                "times servo_rate_hz must be below " + std::to_string(kMaxTimeSamples) +
                    " samples");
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
  num_samples_ = CheckedInteger(std::floor(options_.horizon_s / sample_time_s_ + 1e-9) + 1, 2,
                                kMaxTimeSamples, "DesignEvaluator: samples over horizon_s");
  metrics_options_.absolute_band = spec_.settling_band_m;

  // The plant as the loop sees it (ZOH at the servo period for the sampled-data loop,
  // continuous otherwise), reduced to the command column and the three rows used.
  sampled_plant_ = DiscretizeZeroOrderHold(plant_, sample_time_s_);
  const bool sampled_loop = options_.implementation == ControllerImplementation::kSampledData;
  const StateSpace& loop_plant = sampled_loop ? sampled_plant_ : plant_;
  Ap_ = loop_plant.A;
  b_ = loop_plant.B.col(ports_.command_input);
  cp_ = loop_plant.C.row(ports_.position_output);
  cv_ = loop_plant.C.row(ports_.velocity_output);
  cz_ = loop_plant.C.row(ports_.performance_output);
  ReduceToControllerHessenberg();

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
    // Exact plant response at any frequency (for the refinement), and the base grid with the
    // plant's lightly damped mode frequencies inserted; per design the closed-loop ones are
    // added (Fill).
    const double margin_T = sampled ? sample_time_s_ : 0.0;
    Eigen::MatrixXd C(2, Ap_.rows());
    C.row(0) = cp_;
    C.row(1) = cv_;
    margin_plant_ = BlockDiagonalFrequencyResponse(Ap_, b_, C, margin_T);
    const Eigen::VectorXd base = MarginFrequencyGrid(options_.margins, margin_T);
    margin_grid_ = MarginGridWithModes(
        base, LightlyDampedFrequencies(margin_plant_.eigenvalues(), margin_T, base[0],
                                       base[base.size() - 1], options_.margins));
    // The grid responses from the same block-diagonal form as the refinement (O(n) per
    // frequency, both outputs from one resolvent) instead of a dense refined solve per
    // frequency: construction with margins cost ~4 ms per plant that way, most of a robust
    // run's spec-yield validation. D = 0 is required above, so the two agree.
    margin_Pp_.resize(margin_grid_.size());
    margin_Pv_.resize(margin_grid_.size());
    margin_points_.resize(margin_grid_.size());
    for (Eigen::Index i = 0; i < margin_grid_.size(); ++i) {
      const std::array<std::complex<double>, 2> pv =
          margin_plant_.EvaluatePair(margin_grid_[i], 0, 1);
      margin_Pp_[i] = pv[0];
      margin_Pv_[i] = pv[1];
      // As ControllerFrequencyResponse::Evaluate forms it (so the controller's response at the
      // point is the same number).
      margin_points_[i] = sampled ? std::polar(1.0, margin_grid_[i] * sample_time_s_)
                                  : std::complex<double>(0.0, margin_grid_[i]);
    }
  }
}

// Qh = P0 Qhess: P0 the Householder reflector with P0 b = beta e1, Qhess the Hessenberg
// reduction of P0 Ap P0, whose reflectors act on rows/columns 1..n-1 and so keep e1. Checked by
// its residual (orthogonal reductions are backward stable, so the check only catches the
// impossible; then the dense loop is used).
void DesignEvaluator::ReduceToControllerHessenberg() {
  const Eigen::Index n = Ap_.rows();
  hessenberg_A_.resize(0, 0);
  if (n == 0 || !Ap_.allFinite() || !b_.allFinite()) return;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd A1 = Ap_;
  double beta = b_[0];
  if (n > 1) {
    Eigen::VectorXd essential(n - 1);
    double tau = 0.0;
    b_.makeHouseholder(essential, tau, beta);
    Eigen::VectorXd work(n);
    A1.applyHouseholderOnTheLeft(essential, tau, work.data());
    A1.applyHouseholderOnTheRight(essential, tau, work.data());
    P.applyHouseholderOnTheRight(essential, tau, work.data());
  }
  const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg(A1);
  const Eigen::MatrixXd Q = P * Eigen::MatrixXd(hessenberg.matrixQ());
  Eigen::MatrixXd H = hessenberg.matrixH();  // zeros below the subdiagonal
  Eigen::VectorXd beta_e1 = Eigen::VectorXd::Zero(n);
  beta_e1[0] = beta;
  const double scale = std::max({1.0, Ap_.norm(), b_.norm()});
  const double residual = (Q * H * Q.transpose() - Ap_).norm() + (Q * beta_e1 - b_).norm() +
                          (Q.transpose() * Q - Eigen::MatrixXd::Identity(n, n)).norm() * scale;
  if (!(residual <=
        1e3 * static_cast<double>(n) * std::numeric_limits<double>::epsilon() * scale)) {
    return;
  }
  hessenberg_A_ = std::move(H);
  hessenberg_b_ = beta;
  hessenberg_cp_ = cp_ * Q;
  hessenberg_cv_ = cv_ * Q;
  // Shift hints for the closed-loop eigenvalues: the plant's own (once per evaluator). They
  // save a fifth of the QR sweeps on the 13-state belt-drive loops (20-22 instead of 22-28).
  const Eigen::EigenSolver<Eigen::MatrixXd> plant_eigen(Ap_, false);
  if (plant_eigen.info() == Eigen::Success) {
    const Eigen::VectorXcd& poles = plant_eigen.eigenvalues();
    loop_plant_poles_.resize(poles.size());
    Eigen::Index count = 0;
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      if (poles[i].imag() >= 0.0) loop_plant_poles_[count++] = poles[i];
    }
    loop_plant_poles_.conservativeResize(count);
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

namespace {

// Scratch storage reused by every evaluation on this thread (Evaluate() is const and may run
// concurrently on one evaluator, so the workspace cannot live in the evaluator). Sizes repeat
// from one evaluation to the next, so after the first one nothing is allocated here.
struct EvaluationWorkspace {
  Eigen::MatrixXd loop;     // closed-loop generator / transition matrix in w = [x; xc; r]
  Eigen::MatrixXd scaled;   // loop · T (continuous mode)
  Eigen::MatrixXd outputs;  // rows: performance output, command (in w)
  Eigen::VectorXd w0;
  AutonomousOutputPropagator propagator;
  Eigen::MatrixXd structured_loop;  // [xc; x~] closed loop in controller-Hessenberg form
  RealEigenvalueSolver eigenvalues;
  Eigen::VectorXcd dense_poles;  // fallback (Eigen::EigenSolver on the loop)
  std::vector<double> extra;  // closed-loop mode frequencies for the margin grid
  Eigen::VectorXd omega;      // margin grid of this design
  Eigen::VectorXcd loop_gain;
  Eigen::VectorXcd grid_gain;  // L on the plant's precomputed margin grid
};

EvaluationWorkspace& ThreadWorkspace() {
  thread_local EvaluationWorkspace workspace;
  return workspace;
}

// Stability from the poles, by ClassifyPoles' rule (a pole within `tolerance` of the boundary
// is marginal), without building its text.
struct PoleStability {
  LoopStability stability = LoopStability::kStable;
  double spectral_abscissa = 0.0;
};
PoleStability Classify(const Eigen::VectorXcd& poles, bool discrete, double tolerance) {
  PoleStability result;
  result.spectral_abscissa = discrete ? 0.0 : -1.0;
  bool marginal = false, unstable = false;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const std::complex<double> p = poles[i];
    const double measure = discrete ? std::abs(p) : p.real();
    const double violation = discrete ? std::abs(p) - 1.0 : p.real() / std::max(1.0, std::abs(p));
    if (i == 0 || measure > result.spectral_abscissa) result.spectral_abscissa = measure;
    if (violation > tolerance) {
      unstable = true;
    } else if (violation >= -tolerance) {
      marginal = true;
    }
  }
  result.stability = unstable   ? LoopStability::kUnstable
                     : marginal ? LoopStability::kMarginallyStable
                                : LoopStability::kStable;
  return result;
}

}  // namespace

// The loop with the step reference as a constant state w = [x; xc; r] is autonomous:
//   u   = kx x + Cc xc + dr r,   kx = dp cp + dv cv     (dp, dv, dr: the controller's D)
//   x'  = Ap x + b u                                    (x+ for the sampled-data loop)
//   xc' = (Bc_p cp + Bc_v cv) x + Ac xc + Bc_r r
//   r'  = 0                                             (r+ = r)
// Sampled-data loop (plant ZOH at T, controller discrete at T): the transition matrix is that
// matrix itself (with 1 for r+ = r) -- exactly CloseLoopWithPlant's discrete loop. Continuous
// controller: the generator F above, and the transition over one sample is expm(F T): exact for
// the constant reference (one (n + nc + 1)-square exponential per design). The samples then
// come from AutonomousOutputPropagator (exact blocked propagation, no eigen-decomposition, so
// the same speed and accuracy for every plant, defective or not). The closed-loop poles are the
// eigenvalues of the [x; xc] block.
void DesignEvaluator::Fill(DesignEvaluation& result,
                           const StateSpace& continuous_controller) const {
  const bool sampled = options_.implementation == ControllerImplementation::kSampledData;
  result.controller = continuous_controller;
  StateSpace sampled_controller;  // only the sampled-data loop needs a copy
  if (sampled) {
    sampled_controller = DiscretizeController(continuous_controller, options_.servo_rate_hz,
                                              options_.discretization);
  }
  const StateSpace& controller = sampled ? sampled_controller : continuous_controller;
  const Eigen::Index n = Ap_.rows();
  const Eigen::Index nc = controller.num_states();
  const Eigen::Index m = n + nc + 1;
  const double T = sample_time_s_;
  const Eigen::Index N = num_samples_;
  const double r = spec_.travel_m;
  const double dr = controller.D(0, 0), dp = controller.D(0, 1), dv = controller.D(0, 2);

  EvaluationWorkspace& ws = ThreadWorkspace();
  Eigen::MatrixXd& F = ws.loop;
  F.setZero(m, m);
  F.topLeftCorner(n, n) = Ap_;
  F.topLeftCorner(n, n).noalias() += b_ * (dp * cp_ + dv * cv_);
  F.block(0, n, n, nc).noalias() = b_ * controller.C.row(0);
  F.block(0, m - 1, n, 1) = dr * b_;
  F.block(n, 0, nc, n).noalias() = controller.B.col(1) * cp_;
  F.block(n, 0, nc, n).noalias() += controller.B.col(2) * cv_;
  F.block(n, n, nc, nc) = controller.A;
  F.block(n, m - 1, nc, 1) = controller.B.col(0);

  // ---- stability: eigenvalues of the closed loop ----
  // In the coordinates [xc; x~] (x = Qh x~, see ReduceToControllerHessenberg) the loop is
  //   [ Ac              Bc_p cp~ + Bc_v cv~ ]
  //   [ beta e1 Cc      H + beta e1 kx~     ],   kx~ = dp cp~ + dv cv~,
  // an orthogonal similarity of F's [x; xc] block, upper Hessenberg except in the controller
  // rows (exactly Hessenberg for nc <= 1), so the eigenvalue solver's reduction has little or
  // nothing to do and its QR sweeps touch only the active window.
  const Eigen::VectorXcd* poles_found = nullptr;
  if (hessenberg_A_.rows() == n) {
    Eigen::MatrixXd& M = ws.structured_loop;
    M.resize(nc + n, nc + n);
    M.topLeftCorner(nc, nc) = controller.A;
    M.topRightCorner(nc, n).noalias() = controller.B.col(1) * hessenberg_cp_;
    M.topRightCorner(nc, n).noalias() += controller.B.col(2) * hessenberg_cv_;
    M.bottomLeftCorner(n, nc).setZero();
    M.block(nc, 0, 1, nc) = hessenberg_b_ * controller.C.row(0);
    M.bottomRightCorner(n, n) = hessenberg_A_;
    M.row(nc).tail(n) +=
        (hessenberg_b_ * dp) * hessenberg_cp_ + (hessenberg_b_ * dv) * hessenberg_cv_;
    if (ws.eigenvalues.compute(M, loop_plant_poles_) == Eigen::Success) {
      poles_found = &ws.eigenvalues.eigenvalues();
    }
  }
  if (poles_found == nullptr) {
    ws.dense_poles =
        Eigen::EigenSolver<Eigen::MatrixXd>(F.topLeftCorner(n + nc, n + nc), false).eigenvalues();
    poles_found = &ws.dense_poles;
  }
  const Eigen::VectorXcd& poles = *poles_found;
  const PoleStability classification =
      Classify(poles, sampled, options_.closed_loop.stability_tolerance);
  std::string hidden_modes_note;
  result.stability = classification.stability;
  result.spectral_abscissa = classification.spectral_abscissa;
  if (options_.record_poles) result.closed_loop_poles = poles;
  if (classification.stability != LoopStability::kStable) {
    // Poles on or beyond the boundary: a mode the loop can neither move nor see (e.g. a free
    // base whose position is a closed-loop pole at 0) leaves the input-output responses bounded
    // and is reported, not refused (issue 11, item 8). Only this slow path pays for the Kalman
    // decomposition of the whole loop.
    const ClosedLoop loop = CloseLoop(plant_, controller, options_.signals, options_.closed_loop);
    result.stability = loop.stability;
    result.spectral_abscissa = loop.spectral_abscissa;
    if (!loop.is_input_output_stable()) {
      result.status = EvaluationStatus::kUnstable;
      result.message = "closed loop " + loop.message;
      return;
    }
    hidden_modes_note = "; closed loop " + loop.message;
  }

  // ---- step response ----
  if (sampled) {
    F(m - 1, m - 1) = 1.0;
  } else {
    ws.scaled = F * T;
    F = MatrixExponential(ws.scaled);
  }
  ws.outputs.setZero(2, m);
  ws.outputs.block(0, 0, 1, n) = cz_;
  ws.outputs.block(1, 0, 1, n) = dp * cp_ + dv * cv_;
  ws.outputs.block(1, n, 1, nc) = controller.C.row(0);
  ws.outputs(1, m - 1) = dr;
  ws.w0.setZero(m);
  ws.w0[m - 1] = r;
  ws.propagator.Run(F, ws.w0, ws.outputs, N);
  const auto y = ws.propagator.output(0);
  const auto u = ws.propagator.output(1);
  // One batch pass, bit for bit the StepMetricsAccumulator's metrics (uniform_step_metrics.h);
  // the envelope from the last sample before the settling deadline on (see the header).
  const UniformStepMetrics metrics =
      ComputeUniformStepMetrics(y, u, T, r, metrics_options_, spec_.settling_time_s - T);
  result.step = metrics.metrics;
  result.settling_envelope_m = metrics.envelope;
  if (options_.record_time_series) {
    result.time_s.resize(N);
    for (Eigen::Index k = 0; k < N; ++k) result.time_s[k] = static_cast<double>(k) * T;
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

  // ---- margins: base grid (plant responses precomputed) + the frequencies of the lightly
  // damped closed-loop poles (where |S| spikes), refined on the exact loop ----
  if (options_.compute_margins) {
    const ControllerFrequencyResponse controller_response(controller);
    const PlantControllerLoopGain exact(margin_plant_, controller_response);
    const Eigen::Index G = margin_grid_.size();
    // The precomputed points are the controller's own when it is sampled at the servo period
    // (sampled-data) or continuous (continuous mode), i.e. always here; checked, not assumed.
    const bool same_point = controller.sample_time_s == (sampled ? sample_time_s_ : 0.0);
    std::vector<double>& extra = ws.extra;
    extra = LightlyDampedFrequencies(poles, sampled ? T : 0.0, margin_grid_[0],
                                     margin_grid_[G - 1], options_.margins);
    std::sort(extra.begin(), extra.end());
    // L on the base grid, from the precomputed plant responses and points. A one-state
    // controller (the first-order FRLQ weight) is evaluated in closed form, C(z) = D +
    // c b / (z - a), in one tight loop (the general path costs a call and a modal loop per
    // point: a sixth of an evaluation with margins); others through ControllerFrequencyResponse.
    Eigen::VectorXcd& grid_gain = ws.grid_gain;
    grid_gain.resize(G);
    if (same_point && controller.num_states() == 1) {
      const double a = controller.A(0, 0), cc = controller.C(0, 0);
      const double gp = cc * controller.B(0, 1), gv = cc * controller.B(0, 2);
      const double d_p = controller.D(0, 1), d_v = controller.D(0, 2);
      for (Eigen::Index i = 0; i < G; ++i) {
        const std::complex<double> w = ComplexReciprocal(margin_points_[i] - a);
        grid_gain[i] = -((d_p + gp * w) * margin_Pp_[i] + (d_v + gv * w) * margin_Pv_[i]);
      }
    } else {
      for (Eigen::Index i = 0; i < G; ++i) {
        const auto c = same_point ? controller_response.EvaluateAt(margin_points_[i])
                                  : controller_response.Evaluate(margin_grid_[i]);
        grid_gain[i] = -(c[0] * margin_Pp_[i] + c[1] * margin_Pv_[i]);
      }
    }
    ws.omega.resize(G + static_cast<Eigen::Index>(extra.size()));
    ws.loop_gain.resize(ws.omega.size());
    Eigen::Index count = 0, i = 0;
    std::size_t j = 0;
    while (i < G || j < extra.size()) {
      const bool from_grid = j >= extra.size() || (i < G && margin_grid_[i] <= extra[j]);
      const double w = from_grid ? margin_grid_[i] : extra[j];
      if (count == 0 || w > ws.omega[count - 1] * (1.0 + 1e-12)) {
        ws.omega[count] = w;
        if (from_grid) {
          ws.loop_gain[count] = grid_gain[i];
        } else {
          ws.loop_gain[count] = exact(w);
        }
        ++count;
      }
      if (from_grid) {
        ++i;
      } else {
        ++j;
      }
    }
    result.margins = ComputeMarginsRefined(ws.omega.head(count), ws.loop_gain.head(count), exact,
                                           result.stability, options_.margins);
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
  // Literal pieces only (the poles and the spec flags are in the result already).
  if (result.spec.met()) {
    result.message = "spec met";
  } else {
    result.message = "spec not met:";
    if (!result.spec.settled_in_time) result.message += " settling";
    if (!result.spec.overshoot_ok) result.message += " overshoot";
    if (!result.spec.steady_state_ok) result.message += " steady_state_error";
    if (!result.spec.command_limit_ok) result.message += " command_limit";
    if (!result.spec.phase_margin_ok) result.message += " phase_margin";
    if (!result.spec.gain_margin_ok) result.message += " gain_margin";
  }
  result.message += hidden_modes_note;
}

}  // namespace frlq
