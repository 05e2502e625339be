// The tuning problem: the optimizer's view of "find weights (or PD gains) that meet the spec on
// the truth model(s) and minimize the configured objective".
//
// Variables: the free design variables of the DesignSpace in [0, 1] coordinates (design_space.h),
// plus, in the sampled formulation with more than one truth model, an epigraph variable t in
// [0, 4] (minimize t subject to f_m(x)/f_ref <= t for every model m, which keeps the worst case
// smooth for Ipopt).
// Objective: the configured metric, worst case over the truth models, divided by its value at the
// initial point (f_ref) so that the optimizers see O(1) numbers.
// Constraints g(x) <= 0, concatenated over the truth models (see ConstraintFormulation):
//   metrics: settling time / limit - 1, overshoot / limit - 1, steady-state error / limit - 1,
//            [peak |u| / limit - 1], [1 - phase margin / minimum], [1 - gain margin / minimum]
//   sampled: per constraint sample t_k: y_k / ((1 + overshoot) x_ref) - 1; for t_k >= settling
//            time: (y_k - x_ref)/band - 1 and (x_ref - y_k)/band - 1; [±u_k / limit - 1];
//            the steady-state error and margin rows as in metrics. With a constraint window
//            (EffectiveConstraintWindowS > 0; the Ipopt default) each signal's samples are cut
//            into consecutive windows of that many constraint samples and every window is one
//            row, the maximum of its samples' rows, in the same order (per window: overshoot;
//            band upper, band lower; command upper, command lower). Same feasible set; about
//            200 rows instead of ~19,500 on a 3-model, 1.5 s, 1 kHz problem. The row's gradient
//            is the active (first maximal) sample's.
// A design that cannot be synthesized or whose loop is unstable gets +infinity everywhere (the
// optimizers never accept a non-finite point as best; Ipopt cuts its step back).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "control/design_evaluator.h"
#include "control/design_sensitivity.h"
#include "tune/optimizer_problem.h"
#include "tune/tuning_config.h"

namespace frlq {

/// One truth model of the worst-case set.
struct TruthModel {
  std::string label;  ///< "stroke_offset_m=-0.25", "stroke_offset_m=0, sample 3", "nominal"
  /// The swept parameters' values of this model (name, value in the parameter's unit), in the
  /// order of the config's models.sweep.
  std::vector<std::pair<std::string, double>> swept_values;
  int parameter_sample = -1;  ///< log-normal sample (models.samples); -1 = none
  int identification_draw = -1;  ///< draw from models.from_identification; -1 = none
  StateSpace plant;
};

/// Builds the truth-model set of a config (problem, parameter file and values, the cartesian
/// product of the sweeps, log-normal parameter samples drawn with the configured seed). Throws
/// InputError for unknown parameter names and unphysical swept values.
std::vector<TruthModel> BuildTruthModels(const TuningConfig& config);

/// The validation plants of models.from_identification: validation_sample_count draws from an
/// independent stream (ValidationSeed), each at every sweep combination; empty without it.
std::vector<TruthModel> BuildValidationModels(const TuningConfig& config);
/// Seed of the validation draws: another stream of models.from_identification.seed.
std::uint64_t ValidationSeed(const TuningConfig& config);

/// The EvaluationOptions of a config's evaluation settings on a problem: the simulation
/// settings from `settings`, the loop signals and disturbance tests from the spec
/// (WithProblemSettings), a signal named in `settings` replacing the spec's. Every command that
/// judges a design (evaluate, tune, run) builds its options here, so that the same design on the
/// same model gets the same verdict.
EvaluationOptions MakeEvaluationOptions(const EvaluationSettings& settings, const Spec& spec);
/// MakeEvaluationOptions(config.evaluation, spec).
EvaluationOptions MakeEvaluationOptions(const TuningConfig& config, const Spec& spec);
/// MakeEvaluationOptions with margins, poles and time series recorded: the options of every
/// detailed evaluation that a result reports (tune's best design, evaluate, run's report).
EvaluationOptions MakeDetailedEvaluationOptions(const EvaluationSettings& settings,
                                                const Spec& spec);

class TuningProblem final : public OptimizationProblem {
 public:
  TuningProblem(const TuningConfig& config, const std::vector<TruthModel>& models,
                const StateSpace& design_model, const Spec& spec);

  int num_variables() const override;
  int num_constraints() const override { return num_constraints_; }
  Eigen::VectorXd lower_bounds() const override;
  Eigen::VectorXd upper_bounds() const override;
  Eigen::VectorXd initial_point() const override;
  std::string name() const override;
  double Objective(const Eigen::VectorXd& x) override { return Evaluate(x).objective; }
  Eigen::VectorXd Constraints(const Eigen::VectorXd& x) override { return Evaluate(x).constraints; }
  ProblemEvaluation Evaluate(const Eigen::VectorXd& x) override;
  /// Exact gradients (control/design_sensitivity.h: Riccati sensitivity, forward sensitivities
  /// of the sampled step, analytic disturbance amplitudes, implicit-function margins) when
  /// config.gradients is exact and ExactGradientsUnsupported(config) is empty; otherwise false
  /// and the backends use finite differences. Rows of a max (worst model, peak command, the
  /// metrics formulation's maxima) take the active term's gradient: generalized derivatives at
  /// ties. The settling-time objective gets the derivative of its interpolated band crossing
  /// (of the not-settled fallback when it did not settle); where a lobe touches the band it
  /// jumps, and the gradient is that of the branch evaluated. A point that cannot be evaluated
  /// gets NaN gradients.
  bool HasGradients() const override { return exact_gradients_; }
  Eigen::VectorXd ObjectiveGradient(const Eigen::VectorXd& x) override;
  Eigen::MatrixXd ConstraintJacobian(const Eigen::VectorXd& x) override;
  /// "exact", or "finite_difference" with the reason when exact gradients were asked for but are
  /// not available ("finite_difference (integral_weight is free ...)").
  const std::string& gradient_method() const { return gradient_method_; }
  /// The design's values without the epigraph variable: objective = the worst-case objective
  /// over the truth models relative to objective_reference(), constraints = the spec rows of
  /// every model (num_constraints() less the epigraph rows). design_x has size
  /// design().num_free(). Evaluate() at the smallest feasible t gives the same values (the
  /// global verification samples the design space through this; tuning_verification.h).
  ProblemEvaluation EvaluateDesign(const Eigen::Ref<const Eigen::VectorXd>& design_x);
  /// Size of EvaluateDesign's constraints: num_constraints() less the epigraph rows.
  int num_design_constraints() const {
    return num_constraints_ - (epigraph_ ? static_cast<int>(evaluators_.size()) : 0);
  }

  /// Full evaluations of the design at optimizer point x on every truth model (with time
  /// series, poles and margins, for the results and reports).
  std::vector<DesignEvaluation> EvaluateInDetail(const Eigen::VectorXd& x) const;
  /// The fast evaluations (no time series unless the formulation needs them) of design_x
  /// (size design().num_free()) on every truth model, in order: the ones Evaluate() reads. The
  /// FRLQ controller is synthesized once for all models (it depends on the design model only);
  /// the values equal DesignEvaluator::Evaluate's on each model.
  std::vector<DesignEvaluation> EvaluateOnEveryModel(
      const Eigen::Ref<const Eigen::VectorXd>& design_x) const;
  /// The design part of x (drops the epigraph variable).
  Eigen::VectorXd DesignPart(const Eigen::VectorXd& x) const;
  /// Objective metric of one evaluation in its physical unit (s, m, command units, m² s);
  /// +infinity when not evaluated.
  double ObjectiveMetric(const DesignEvaluation& e) const;
  double objective_reference() const { return objective_reference_; }
  bool uses_epigraph() const { return epigraph_; }
  const DesignSpace& design() const { return config_.design; }
  const TuningConfig& config() const { return config_; }
  /// Names of the constraint rows (for reports), size num_constraints().
  std::vector<std::string> ConstraintNames() const;

 private:
  DesignEvaluation EvaluateOn(const DesignEvaluator& evaluator,
                              const Eigen::Ref<const Eigen::VectorXd>& design_x) const;
  int ConstraintsPerModel() const;
  // Rows of one sampled signal over constraint samples [begin, num_sampled_): its windows.
  int NumWindows(int begin) const;
  // The constraint sample in window [begin, end) with the largest sign * v at it (the first on
  // ties); v is a simulated series (position or command).
  int ArgMaxSample(const Eigen::VectorXd& v, int begin, int end, double sign) const;
  // ArgMaxSample for sign +1 (high) and -1 (low) in one pass.
  struct WindowExtremes {
    int high, low;
  };
  WindowExtremes ArgExtremeSamples(const Eigen::VectorXd& v, int begin, int end) const;
  Eigen::Index SeriesIndex(int k, Eigen::Index n) const {
    return std::min<Eigen::Index>(static_cast<Eigen::Index>(k) * sample_stride_, n - 1);
  }
  void AppendConstraints(const DesignEvaluation& e, Eigen::VectorXd& g, int& row) const;
  // Gradients: the sensitivity of the design on one truth model along every free coordinate,
  // the objective metric's gradient and the constraint rows' (mirroring ObjectiveMetric and
  // AppendConstraints), and the cache by x (Ipopt asks for the gradient and the Jacobian
  // separately at the same point).
  DesignSensitivity SensitivityOn(const DesignEvaluator& evaluator,
                                  const Eigen::Ref<const Eigen::VectorXd>& design_x) const;
  Eigen::VectorXd ObjectiveMetricGradient(const DesignSensitivity& s, double sample_time_s) const;
  Eigen::VectorXd SettlingTimeGradient(const DesignSensitivity& s, double sample_time_s) const;
  void AppendConstraintGradients(const DesignSensitivity& s, Eigen::MatrixXd& J, int& row) const;
  void ComputeGradients(const Eigen::VectorXd& x);

  TuningConfig config_;
  std::vector<std::string> labels_;
  std::vector<std::unique_ptr<DesignEvaluator>> evaluators_;  // fast: no margins/series
  // For EvaluateInDetail, called once per run: the evaluators with margins, poles and series are
  // built there rather than alongside the fast ones.
  std::vector<StateSpace> plants_;
  StateSpace design_model_;
  Spec spec_;
  EvaluationOptions detailed_options_;
  bool epigraph_ = false;
  bool needs_series_ = false;
  int num_constraints_ = 0;
  int num_sampled_ = 0;           // constraint samples over the horizon
  int first_settled_sample_ = 0;  // first constraint sample at or after the settling time
  int sample_stride_ = 1;         // simulation samples per constraint sample
  int window_samples_ = 1;        // constraint samples per row (1 = no aggregation)
  double objective_reference_ = 1.0;
  double travel_m_ = 0.0;  // the spec's travel, m
  bool exact_gradients_ = false;
  std::string gradient_method_ = "finite_difference";
  bool has_gradient_cache_ = false;
  Eigen::VectorXd gradient_x_, objective_gradient_;
  Eigen::MatrixXd constraint_jacobian_;
};

}  // namespace frlq
