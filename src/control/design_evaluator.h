// Fast, reusable evaluation of one controller design against a fixed plant: the inner loop of
// every tuning run.
//
//   DesignEvaluator evaluator(truth, design_model, spec, options);   // precomputes once
//   DesignEvaluation e = evaluator.Evaluate(weights);                // const, thread-safe
//   DesignEvaluation pd = evaluator.EvaluatePd(25.0, 1.0);
//
// One evaluation = FRLQ synthesis on the design model, the controller sampled at the servo rate,
// a step of spec.travel_m on the evaluation plant over the horizon (sampled-data loop, exact ZOH
// of the plant), step metrics against the spec, the steady-state amplitudes of the paper's
// sinusoidal disturbance tests (from the closed-loop frequency response at the disturbance
// frequency: exact for the linear loop in steady state), the closed-loop poles (stability) and,
// optionally, the margins at the plant input and the time series.
//
// Precomputed in the constructor (design-independent): the plant discretized by exact ZOH at the
// servo period; the plant's frequency responses on the margin grid and at the disturbance
// frequency. Per design, the step comes from the closed loop with the reference as a state,
// propagated exactly in blocks (AutonomousOutputPropagator): no eigen-decomposition of the
// plant, so every plant (defective, ill-conditioned modes) is evaluated at the same speed and
// accuracy; scratch storage is per thread and reused (no allocation in the step loop).
//
// Evaluate() and EvaluatePd() are const and touch no shared mutable state: they may be called
// concurrently from several threads on one evaluator.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "control/closed_loop.h"
#include "control/controller.h"
#include "control/frequency_weight.h"
#include "control/frlq_synthesis.h"
#include "control/margins.h"
#include "linear/block_diagonal_response.h"
#include "linear/state_space.h"
#include "linear/step_metrics.h"
#include "model/spec.h"

namespace frlq {

enum class ControllerImplementation {
  /// Discrete controller at servo_rate_hz (ControllerDiscretization) against the ZOH plant: the
  /// PMAC implementation. Fast path.
  kSampledData,
  /// Continuous controller (the paper's SIMULINK simulation); the continuous closed loop is
  /// discretized per design (slower: one matrix exponential per evaluation).
  kContinuous,
};
const char* ToString(ControllerImplementation implementation);

struct EvaluationOptions {
  /// Plant signals that close the loop and the performance output.
  FeedbackSignals signals;
  ControllerImplementation implementation = ControllerImplementation::kSampledData;
  /// Servo (controller) rate, Hz; also the simulation sample rate. > 0. Default 1 kHz.
  double servo_rate_hz = 1000.0;
  /// How a continuous design is sampled for kSampledData.
  ControllerDiscretization discretization = ControllerDiscretization::kZeroOrderHold;
  /// Step simulation horizon, s. > 0 and >= 2 samples. Default 1.5 s; a problem sets it from its spec
  /// (a few times the settling limit, so that "settled" can be confirmed).
  double horizon_s = 1.5;
  /// Sinusoidal disturbance frequency, rad/s. > 0. The problem's disturbance tests set it
  /// (WithProblemSettings, control/problem_settings.h); the default 1 rad/s is a placeholder
  /// that only matters when an amplitude below is > 0.
  double disturbance_frequency_rad_s = 1.0;
  /// Amplitude of the sinusoid added to the position measurement, m. >= 0 (0 = not evaluated,
  /// the default; the problem's position_measurement test sets it).
  double position_disturbance_amplitude_m = 0.0;
  /// Amplitude of the sinusoid added to the command u, in command units. >= 0 (0 = not
  /// evaluated, the default; the problem's command test sets it).
  double forward_disturbance_amplitude = 0.0;
  /// Compute the margins at the plant input (costs one controller evaluation per grid point).
  bool compute_margins = true;
  MarginOptions margins;
  /// Copy the closed-loop poles into the result. (Stability is always checked from the
  /// eigenvalues of the closed loop; this only decides whether they are returned.)
  bool record_poles = false;
  /// Record time, position and command series in the result.
  bool record_time_series = false;
  FrlqSynthesisOptions synthesis;
  ClosedLoopOptions closed_loop;

  bool IsValid(std::string* error) const;
};

enum class EvaluationStatus {
  kSpecMet,          ///< stable loop meeting settling, overshoot, steady-state error (and limit)
  kSpecNotMet,       ///< stable loop violating at least one spec item (see SpecCheck)
  kSynthesisFailed,  ///< FRLQ synthesis failed (message has the reason; no metrics)
  kUnstable,         ///< closed loop not stable on the evaluation plant (metrics not meaningful)
};
const char* ToString(EvaluationStatus status);

struct SpecCheck {
  bool settled_in_time = false;  ///< settled into the band by spec.settling_time_s
  bool overshoot_ok = false;     ///< overshoot <= spec.overshoot_fraction_max
  bool steady_state_ok = false;  ///< steady-state error <= spec.steady_state_error_max_m
  bool command_limit_ok = true;  ///< peak |u| <= spec.command_limit_v (true when no limit)
  /// Margins at the plant input >= spec.phase_margin_deg_min / gain_margin_db_min (true when
  /// the spec sets no minimum; false when it does and the margins were not computed).
  bool phase_margin_ok = true;
  bool gain_margin_ok = true;
  bool met() const {
    return settled_in_time && overshoot_ok && steady_state_ok && command_limit_ok &&
           phase_margin_ok && gain_margin_ok;
  }
};

struct DesignEvaluation {
  EvaluationStatus status = EvaluationStatus::kSynthesisFailed;
  std::string message;
  /// "frlq" or "pd".
  std::string controller_kind;
  /// FRLQ: the weights; PD: unused (default).
  FrlqWeights weights;
  /// FRLQ: u = -K xa (augmented coordinates); PD: [Kp, Kd].
  Eigen::RowVectorXd K;
  PdGains pd;
  /// Continuous controller [reference, position, velocity] -> u (before sampling).
  StateSpace controller;

  LoopStability stability = LoopStability::kUnstable;
  double spectral_abscissa = 0.0;
  /// Closed-loop poles (when EvaluationOptions::record_poles); discrete (z) for kSampledData.
  Eigen::VectorXcd closed_loop_poles;

  StepMetrics step;
  SpecCheck spec;
  /// Largest |y - travel| over the samples at t > spec.settling_time_s - T (T the sample
  /// period), m: the settling requirement as a continuous function of the design. At most
  /// spec.settling_band_m implies settled_in_time (the interpolated settling time is then at
  /// most the first of those samples' time, <= settling_time_s). NaN when not evaluated.
  double settling_envelope_m = std::numeric_limits<double>::quiet_NaN();
  /// Steady-state amplitude of the performance output for the position-feedback / forward-path
  /// sinusoids, m (NaN when the test is not evaluated), and in encoder counts.
  double position_disturbance_response_m = std::numeric_limits<double>::quiet_NaN();
  double position_disturbance_response_counts = std::numeric_limits<double>::quiet_NaN();
  double forward_disturbance_response_m = std::numeric_limits<double>::quiet_NaN();
  double forward_disturbance_response_counts = std::numeric_limits<double>::quiet_NaN();
  std::optional<LoopMargins> margins;

  /// Time series (when EvaluationOptions::record_time_series).
  Eigen::VectorXd time_s, position_m, command;

  bool ok() const { return status == EvaluationStatus::kSpecMet; }
  bool evaluated() const {
    return status == EvaluationStatus::kSpecMet || status == EvaluationStatus::kSpecNotMet;
  }
  std::string BriefReport() const;
};

namespace internal {
struct DesignSensitivityAccess;  // design_sensitivity.cc
}  // namespace internal

class DesignEvaluator {
 public:
  /// `plant`: continuous evaluation plant (the 13-state truth, or a design model with position
  /// and velocity outputs, see MakeMeasuredDesignPlant) with the outputs named in
  /// options.signals; `design_model`: continuous SISO model the FRLQ synthesis uses.
  /// Throws ContractError on invalid options or models.
  DesignEvaluator(const StateSpace& plant, const StateSpace& design_model, const Spec& spec,
                  const EvaluationOptions& options = {});

  DesignEvaluation Evaluate(const FrlqWeights& weights) const;
  DesignEvaluation EvaluatePd(double kp_per_m, double kd_per_m_s) const;
  /// Any continuous controller [reference, position, velocity] -> u.
  DesignEvaluation EvaluateController(const StateSpace& continuous_controller,
                                      const std::string& kind) const;

  const EvaluationOptions& options() const { return options_; }
  const Spec& spec() const { return spec_; }
  const StateSpace& plant() const { return plant_; }
  const StateSpace& design_model() const { return design_model_; }
  double sample_time_s() const { return sample_time_s_; }

 private:
  // The exact derivatives (design_sensitivity.h) differentiate the same loop from the same
  // precomputed plant data.
  friend struct internal::DesignSensitivityAccess;
  void Fill(DesignEvaluation& result, const StateSpace& continuous_controller) const;
  void ReduceToControllerHessenberg();

  StateSpace plant_;
  StateSpace design_model_;
  Spec spec_;
  EvaluationOptions options_;
  PlantPorts ports_;
  double sample_time_s_ = 0.0;
  Eigen::Index num_samples_ = 0;
  // The plant as the loop sees it (ZOH at the servo period for kSampledData, continuous for
  // kContinuous): x' = Ap x + b u, y_p = cp x, y_v = cv x, y_z = cz x.
  Eigen::MatrixXd Ap_;
  Eigen::VectorXd b_;
  Eigen::RowVectorXd cp_, cv_, cz_;
  // The same plant in controller-Hessenberg coordinates x = Qh x~ (Qh orthogonal):
  // hessenberg_A_ = Qh' Ap Qh upper Hessenberg, Qh' b = hessenberg_b_ e1, rows cp Qh, cv Qh.
  // With the controller states first, the closed loop [xc; x~] is then upper Hessenberg except
  // in the controller's rows, so its eigenvalues (the stability verdict) need no reduction of
  // the whole loop (see Fill). Empty when the reduction failed its residual check (then the
  // dense loop is used).
  Eigen::MatrixXd hessenberg_A_;
  double hessenberg_b_ = 0.0;
  Eigen::RowVectorXd hessenberg_cp_, hessenberg_cv_;
  // Eigenvalues of Ap (imaginary parts >= 0): shift hints for the closed-loop eigenvalues
  // (feedback moves most plant modes little; RealEigenvalueSolver::compute with hints).
  Eigen::VectorXcd loop_plant_poles_;
  StateSpace sampled_plant_;  // ZOH plant in original coordinates
  // Frequency responses of the (sampled, for kSampledData) plant: exact at any frequency
  // (margin refinement) and precomputed on the margin grid.
  BlockDiagonalFrequencyResponse margin_plant_;
  Eigen::VectorXd margin_grid_;
  // The grid's evaluation points e^{jωT} (sampled-data) or jω (continuous): one sincos per
  // frequency per plant instead of per design.
  Eigen::VectorXcd margin_points_;
  Eigen::VectorXcd margin_Pp_, margin_Pv_;
  std::complex<double> disturbance_Pp_, disturbance_Pv_, disturbance_Pz_;
  StepMetricsOptions metrics_options_;
};

/// A design model (states [position, velocity]) as an evaluation plant: outputs = all states,
/// named after the states (e.g. slide_position_m, slide_velocity_m_s), input "command".
StateSpace MakeMeasuredDesignPlant(const StateSpace& design_model);

}  // namespace frlq
