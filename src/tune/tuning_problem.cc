#include "tune/tuning_problem.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "control/problem_settings.h"
#include "core/checked_conversion.h"
#include "core/count_limits.h"
#include "core/input_error.h"
#include "model/parameter_overrides.h"
#include "model/problem.h"
#include "tune/design_directions.h"
#include "tune/identified_uncertainty.h"

namespace frlq {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Upper bound of the epigraph variable t (objective relative to the initial design): the
// optimum is expected well below the initial design's value (t = 1); 4 leaves room for initial
// points that the optimizer must first make feasible.
constexpr double kEpigraphUpper = 4.0;

std::string Number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

}  // namespace

namespace {

// The fit's draws as parameter vectors over `nominal` (parameters the fit does not name keep
// their values). Throws InputError when the fit names a parameter the problem lacks.
std::vector<Eigen::VectorXd> IdentificationDraws(const TuningConfig& config,
                                                 const MechanicalNetwork& network,
                                                 const Eigen::VectorXd& nominal, int count,
                                                 std::uint64_t seed) {
  const IdentifiedUncertainty fit = LoadIdentifiedUncertainty(
      config.models.identification_file, config.path, "models.from_identification.file");
  for (const IdentifiedParameter& p : fit.parameters) {
    if (!network.HasParameter(p.name)) {
      throw InputError(config.models.identification_file, "parameters", p.name,
                       "a parameter of " + network.file() + " (the identification was of " +
                           "another model than the tuning problem's)");
    }
  }
  std::vector<Eigen::VectorXd> out;
  for (const auto& draw : fit.Draw(count, seed)) {
    Eigen::VectorXd p = nominal;
    for (const auto& [name, value] : draw) p[network.ParameterIndex(name)] = value;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

std::uint64_t ValidationSeed(const TuningConfig& config) {
  // Another stream of the same seed: a fixed odd offset (the golden-ratio increment of
  // splitmix64), so that no validation draw repeats a tuning draw.
  return config.models.identification_seed + 0x9E3779B97F4A7C15ULL;
}

std::vector<TruthModel> BuildValidationModels(const TuningConfig& config) {
  if (config.models.identification_file.empty() || config.models.validation_sample_count == 0) {
    return {};
  }
  TuningConfig validation = config;
  validation.models.parameter_sample_count = 0;
  validation.models.identification_sample_count = config.models.validation_sample_count;
  validation.models.identification_seed = ValidationSeed(config);
  std::vector<TruthModel> models = BuildTruthModels(validation);
  // Drop the nominal plants: the validation set is the draws only.
  std::vector<TruthModel> draws;
  for (TruthModel& m : models) {
    if (m.identification_draw >= 0) draws.push_back(std::move(m));
  }
  return draws;
}

std::vector<TruthModel> BuildTruthModels(const TuningConfig& config) {
  Problem problem = LoadProblem(config.problem_directory, config.parameters_file);
  const MechanicalNetwork& network = problem.truth;
  Eigen::VectorXd nominal = network.nominal_parameters();
  if (!config.parameter_values.empty()) {
    nominal = ApplyParameterOverrides(network, config.parameter_values, nominal,
                                      config.path + ": parameter_values");
  }
  for (const auto& [name, sd] : config.models.parameter_relative_sd) {
    if (!network.HasParameter(name)) {
      throw InputError(config.path, "models.samples.relative_sd." + name, name,
                       "a parameter of " + network.file());
    }
    (void)sd;
  }
  std::vector<Eigen::Index> sweep_index;
  for (const ParameterSweep& sweep : config.models.sweep) {
    if (!network.HasParameter(sweep.name)) {
      throw InputError(config.path, "models.sweep." + sweep.name, sweep.name,
                       "a parameter of " + network.file());
    }
    sweep_index.push_back(network.ParameterIndex(sweep.name));
  }
  // Parameter samples: log-normal, p = p0 * exp(sd * N(0,1)), drawn once in a fixed order from
  // the configured seed so that the same config gives the same set.
  std::mt19937_64 rng(config.models.parameter_sample_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::VectorXd> samples = {nominal};
  for (int s = 0; s < config.models.parameter_sample_count; ++s) {
    Eigen::VectorXd p = nominal;
    for (const auto& [name, sd] : config.models.parameter_relative_sd) {
      const Eigen::Index i = network.ParameterIndex(name);
      p[i] *= std::exp(sd * normal(rng));
    }
    samples.push_back(p);
  }
  // Draws from the identification's covariance, after the log-normal ones.
  const std::size_t first_draw = samples.size();
  if (!config.models.identification_file.empty() && config.models.identification_sample_count > 0) {
    for (Eigen::VectorXd& p :
         IdentificationDraws(config, network, nominal, config.models.identification_sample_count,
                             config.models.identification_seed)) {
      samples.push_back(std::move(p));
    }
  }
  // Cartesian product of the sweeps, the last varying fastest (an odometer over the indices).
  std::size_t combinations = 1;
  for (const ParameterSweep& sweep : config.models.sweep) combinations *= sweep.values.size();
  std::vector<TruthModel> models;
  for (std::size_t c = 0; c < combinations; ++c) {
    std::vector<std::pair<std::string, double>> swept;
    std::size_t rest = c;
    for (std::size_t k = config.models.sweep.size(); k-- > 0;) {
      const ParameterSweep& sweep = config.models.sweep[k];
      swept.insert(swept.begin(), {sweep.name, sweep.values[rest % sweep.values.size()]});
      rest /= sweep.values.size();
    }
    std::string label;
    for (const auto& [name, value] : swept) {
      label += (label.empty() ? "" : ", ") + name + "=" + Number(value);
    }
    for (std::size_t s = 0; s < samples.size(); ++s) {
      Eigen::VectorXd p = samples[s];
      for (std::size_t k = 0; k < swept.size(); ++k) p[sweep_index[k]] = swept[k].second;
      const std::string invalid = network.ValidateParameters(p);
      if (!invalid.empty()) {
        throw InputError(config.path, "models.sweep", label.empty() ? "nominal" : label,
                         "physical parameters (" + invalid + ")");
      }
      TruthModel m;
      m.swept_values = swept;
      std::string sample_label;
      if (s >= first_draw) {
        m.identification_draw = static_cast<int>(s - first_draw);
        sample_label = "fit draw " + std::to_string(s - first_draw);
      } else if (s > 0) {
        m.parameter_sample = static_cast<int>(s) - 1;
        sample_label = "sample " + std::to_string(s - 1);
      }
      m.label = label.empty() ? (s == 0 ? "nominal" : sample_label)
                              : label + (s == 0 ? "" : ", " + sample_label);
      m.plant = network.AssembleStateSpace(p);
      models.push_back(std::move(m));
    }
  }
  return models;
}

EvaluationOptions MakeEvaluationOptions(const EvaluationSettings& s, const Spec& spec) {
  EvaluationOptions o = WithProblemSettings(EvaluationOptions{}, spec);
  if (!s.position_output.empty()) o.signals.position_output = s.position_output;
  if (!s.velocity_output.empty()) o.signals.velocity_output = s.velocity_output;
  if (!s.performance_output.empty()) o.signals.performance_output = s.performance_output;
  if (s.servo_rate_hz > 0.0) {
    o.implementation = ControllerImplementation::kSampledData;
    o.servo_rate_hz = s.servo_rate_hz;
  } else {
    // Continuous controller; the simulation samples at sample_time_s.
    o.implementation = ControllerImplementation::kContinuous;
    o.servo_rate_hz = 1.0 / s.sample_time_s;
  }
  o.discretization = s.discretization == "tustin" ? ControllerDiscretization::kTustin
                                                  : ControllerDiscretization::kZeroOrderHold;
  o.horizon_s = s.horizon_s;
  return o;
}

EvaluationOptions MakeEvaluationOptions(const TuningConfig& config, const Spec& spec) {
  return MakeEvaluationOptions(config.evaluation, spec);
}

EvaluationOptions MakeDetailedEvaluationOptions(const EvaluationSettings& settings,
                                                const Spec& spec) {
  EvaluationOptions o = MakeEvaluationOptions(settings, spec);
  o.compute_margins = true;
  o.record_time_series = true;
  o.record_poles = true;
  return o;
}

TuningProblem::TuningProblem(const TuningConfig& config, const std::vector<TruthModel>& models,
                             const StateSpace& design_model, const Spec& spec_in)
    : config_(config), travel_m_(spec_in.travel_m) {
  Require(!models.empty(), "TuningProblem: no truth models");
  // The evaluators judge against the problem's spec itself (the verdict every command gives);
  // the config's constraints, which may only be stricter, enter as the optimizer's rows g(x).
  const Spec& spec = spec_in;
  EvaluationOptions fast = MakeEvaluationOptions(config, spec);
  const bool needs_margins = config.constraints.phase_margin_deg_min.has_value() ||
                             config.constraints.gain_margin_db_min.has_value() ||
                             spec.phase_margin_deg_min.has_value() ||
                             spec.gain_margin_db_min.has_value();
  // The settling time's gradient finds its band crossing on the recorded series.
  needs_series_ = config.formulation == ConstraintFormulation::kSampled ||
                  config.objective == TuningObjective::kTrackingError ||
                  config.objective == TuningObjective::kSettlingTime;
  fast.compute_margins = needs_margins;
  fast.record_time_series = needs_series_;
  fast.record_poles = false;
  // The disturbance objectives need the problem's test at that injection point.
  if (config.objective == TuningObjective::kFeedbackDisturbance &&
      !(fast.position_disturbance_amplitude_m > 0.0)) {
    throw InputError(config.path, "objective", "feedback_disturbance",
                     "a problem whose spec.yaml declares a position_measurement disturbance");
  }
  if (config.objective == TuningObjective::kForwardDisturbance &&
      !(fast.forward_disturbance_amplitude > 0.0)) {
    throw InputError(config.path, "objective", "forward_disturbance",
                     "a problem whose spec.yaml declares a command disturbance");
  }
  detailed_options_ = MakeDetailedEvaluationOptions(config.evaluation, spec);
  design_model_ = design_model;
  spec_ = spec;
  for (const TruthModel& m : models) {
    labels_.push_back(m.label);
    plants_.push_back(m.plant);
    evaluators_.push_back(std::make_unique<DesignEvaluator>(m.plant, design_model, spec, fast));
  }

  if (config.formulation == ConstraintFormulation::kSampled) {
    const double dt = evaluators_.front()->sample_time_s();
    sample_stride_ = static_cast<int>(std::max<std::int64_t>(
        1, CheckedInteger(std::round(config.constraints.constraint_sample_time_s / dt), 0,
                          kMaxTimeSamples, "constraint_sample_time_s / dt")));
    const int num_samples = static_cast<int>(
        CheckedInteger(std::floor(config.evaluation.horizon_s / dt + 1e-9) + 1, 2, kMaxTimeSamples,
                       "samples over evaluation.horizon_s"));
    num_sampled_ = (num_samples + sample_stride_ - 1) / sample_stride_;
    first_settled_sample_ = num_sampled_;
    for (int k = 0; k < num_sampled_; ++k) {
      if (k * sample_stride_ * dt >= config.constraints.settling_time_s - 1e-12) {
        first_settled_sample_ = k;
        break;
      }
    }
    // Windows: why aggregate at all. Ipopt's cost on the per-sample rows is not the evaluations
    // but its own linear algebra: every constraint row is a slack variable and a row of the KKT
    // system, and with ~19,500 dense rows (3 models x 6500) MUMPS, its ordering and the
    // memset/page faults of the dense Jacobian were 94 % of a 9-10 s run whose 60 evaluations
    // and gradient sets took 0.2 s (perf, issue 10 item 7). A window's maximum has exactly the
    // feasible set of its samples, so the optimum does not move (unlike a KS or p-norm
    // aggregate, which is conservative by up to log(m)/rho and would need that bound carried
    // into the spec margin). Its kinks: where the maximum moves between adjacent samples of one
    // smooth lobe the two gradients differ by O(dt) of the lobe's curvature (a continuous
    // peak, sampled); a jump of the gradient needs two separate peaks of one sign in one
    // window, which a window shorter than the slow oscillation's half period rarely holds.
    const double window_s = EffectiveConstraintWindowS(config);
    const double constraint_dt = sample_stride_ * dt;
    window_samples_ =
        window_s > 0.0
            ? static_cast<int>(std::max<std::int64_t>(
                  1, CheckedInteger(std::round(window_s / constraint_dt), 0, kMaxTimeSamples,
                                    "constraint_window_s / constraint_sample_time_s")))
            : 1;
  }
  epigraph_ = config.formulation == ConstraintFormulation::kSampled && models.size() > 1;
  num_constraints_ = ConstraintsPerModel() * static_cast<int>(models.size()) +
                     (epigraph_ ? static_cast<int>(models.size()) : 0);

  // Objective reference: the worst-case metric at the initial design (1 when that is not finite).
  double worst = 0.0;
  const Eigen::VectorXd x0 = config_.design.initial_point();
  for (const DesignEvaluation& e : EvaluateOnEveryModel(x0)) {
    worst = std::max(worst, ObjectiveMetric(e));
  }
  objective_reference_ = std::isfinite(worst) && worst > 0.0 ? worst : 1.0;

  if (config.gradients == GradientMethod::kExact) {
    const std::string unsupported = ExactGradientsUnsupported(config);
    exact_gradients_ = unsupported.empty();
    gradient_method_ = exact_gradients_ ? "exact" : "finite_difference (" + unsupported + ")";
  }
}

int TuningProblem::num_variables() const { return config_.design.num_free() + (epigraph_ ? 1 : 0); }

Eigen::VectorXd TuningProblem::lower_bounds() const {
  return Eigen::VectorXd::Zero(num_variables());
}

Eigen::VectorXd TuningProblem::upper_bounds() const {
  Eigen::VectorXd upper = Eigen::VectorXd::Ones(num_variables());
  if (epigraph_) upper[upper.size() - 1] = kEpigraphUpper;
  return upper;
}

Eigen::VectorXd TuningProblem::initial_point() const {
  Eigen::VectorXd x(num_variables());
  x.head(config_.design.num_free()) = config_.design.initial_point();
  if (epigraph_) x[x.size() - 1] = std::min(kEpigraphUpper, 1.5);
  return x;
}

std::string TuningProblem::name() const {
  return std::string("tune_") + ToString(config_.design.controller()) + "_" +
         ToString(config_.objective);
}

Eigen::VectorXd TuningProblem::DesignPart(const Eigen::VectorXd& x) const {
  return x.head(config_.design.num_free());
}

DesignEvaluation TuningProblem::EvaluateOn(
    const DesignEvaluator& evaluator, const Eigen::Ref<const Eigen::VectorXd>& design_x) const {
  if (config_.design.controller() == ControllerKind::kPd) {
    const PdGains gains = config_.design.ToPdGains(design_x);
    return evaluator.EvaluatePd(gains.kp_per_m, gains.kd_per_m_s);
  }
  return evaluator.Evaluate(config_.design.ToWeights(design_x));
}

std::vector<DesignEvaluation> TuningProblem::EvaluateOnEveryModel(
    const Eigen::Ref<const Eigen::VectorXd>& design_x) const {
  std::vector<DesignEvaluation> out;
  out.reserve(evaluators_.size());
  if (config_.design.controller() == ControllerKind::kPd || evaluators_.size() == 1) {
    for (const auto& evaluator : evaluators_) out.push_back(EvaluateOn(*evaluator, design_x));
    return out;
  }
  // The FRLQ controller is synthesized on the design model, whatever the truth model: once per
  // design instead of once per truth model (the synthesis was about 9 % of a 9-model run). The
  // rest is DesignEvaluator::Evaluate's own sequence, so the evaluations are the same bits
  // (tuning_problem_test checks it against Evaluate on every model).
  const FrlqWeights weights = config_.design.ToWeights(design_x);
  const FrlqSynthesis synthesis =
      SynthesizeFrlq(design_model_, weights, evaluators_.front()->options().synthesis);
  for (const auto& evaluator : evaluators_) {
    DesignEvaluation e;
    if (synthesis.ok()) {
      e = evaluator->EvaluateController(synthesis.controller, "frlq");
      e.K = synthesis.K;
    } else {
      e.controller_kind = "frlq";
      e.status = EvaluationStatus::kSynthesisFailed;
      e.message = std::string(ToString(synthesis.status)) + ": " + synthesis.message;
    }
    e.weights = weights;
    out.push_back(std::move(e));
  }
  return out;
}

double TuningProblem::ObjectiveMetric(const DesignEvaluation& e) const {
  if (!e.evaluated()) return kInfinity;
  switch (config_.objective) {
    case TuningObjective::kSettlingTime:
      if (e.step.settling_time_absolute_s) return *e.step.settling_time_absolute_s;
      // Not settled within the horizon: beyond the horizon by how far outside the band it ends,
      // so that the optimizer still sees a direction.
      return e.step.horizon_s *
             (1.0 + e.step.steady_state_error / config_.constraints.settling_band_m);
    case TuningObjective::kFeedbackDisturbance:
      return e.position_disturbance_response_m;
    case TuningObjective::kForwardDisturbance:
      return e.forward_disturbance_response_m;
    case TuningObjective::kPeakCommand:
      return e.step.peak_input;
    case TuningObjective::kTrackingError: {
      if (e.time_s.size() < 2) return kInfinity;
      double ise = 0.0;
      for (Eigen::Index k = 1; k < e.time_s.size(); ++k) {
        const double a = e.position_m[k - 1] - travel_m_;
        const double b = e.position_m[k] - travel_m_;
        ise += 0.5 * (a * a + b * b) * (e.time_s[k] - e.time_s[k - 1]);
      }
      return ise;
    }
  }
  return kInfinity;
}

int TuningProblem::ConstraintsPerModel() const {
  const TuningConstraints& c = config_.constraints;
  int rows = 0;
  if (config_.formulation == ConstraintFormulation::kMetrics) {
    rows = 3 + (c.command_limit ? 1 : 0);
  } else {
    rows = NumWindows(0) + 2 * NumWindows(first_settled_sample_) + 1 +
           (c.command_limit ? 2 * NumWindows(0) : 0);
  }
  rows += (c.phase_margin_deg_min ? 1 : 0) + (c.gain_margin_db_min ? 1 : 0);
  return rows;
}

int TuningProblem::NumWindows(int begin) const {
  return (num_sampled_ - begin + window_samples_ - 1) / window_samples_;
}

int TuningProblem::ArgMaxSample(const Eigen::VectorXd& v, int begin, int end, double sign) const {
  const WindowExtremes x = ArgExtremeSamples(v, begin, end);
  return sign > 0.0 ? x.high : x.low;
}

TuningProblem::WindowExtremes TuningProblem::ArgExtremeSamples(const Eigen::VectorXd& v,
                                                               int begin, int end) const {
  // Both extremes in one pass over the window (the rows come in upper/lower pairs), the first
  // sample on ties for each, as ArgMaxSample defines them. The clamp of SeriesIndex only applies
  // to the last constraint sample, so the loop runs on raw strided pointers up to there.
  const Eigen::Index n = v.size();
  WindowExtremes out{begin, begin};
  const double* data = v.data();
  double high = data[SeriesIndex(begin, n)], low = high;
  const auto visit = [&](int k, double value) {
    if (value > high) high = value, out.high = k;
    if (value < low) low = value, out.low = k;
  };
  const Eigen::Index stride = sample_stride_;
  int k = begin + 1;
  for (; k < end && static_cast<Eigen::Index>(k) * stride < n; ++k) visit(k, data[k * stride]);
  for (; k < end; ++k) visit(k, data[n - 1]);
  return out;
}

void TuningProblem::AppendConstraints(const DesignEvaluation& e, Eigen::VectorXd& g,
                                      int& row) const {
  const TuningConstraints& c = config_.constraints;
  const int rows = ConstraintsPerModel();
  if (!e.evaluated()) {
    g.segment(row, rows).setConstant(kInfinity);
    row += rows;
    return;
  }
  const StepMetrics& m = e.step;
  // Each limit is tightened by the relative safety margin so that a point the optimizer accepts
  // as feasible (violation up to its constraint tolerance) strictly meets the spec.
  const double upper = 1.0 - c.constraint_margin;  // value/limit <= upper
  const double lower = 1.0 + c.constraint_margin;  // value/minimum >= lower
  if (config_.formulation == ConstraintFormulation::kMetrics) {
    // The settling requirement as the band envelope from the deadline on: continuous in the
    // design, unlike the settling time, which jumps when a lobe of the response touches the
    // band edge (the local stage of NLopt stalls on such jumps); it implies the spec's
    // interpolated settling time (DesignEvaluation::settling_envelope_m).
    g[row++] = e.settling_envelope_m / c.settling_band_m - upper;
    g[row++] = m.overshoot_fraction / c.overshoot_fraction_max - upper;
    g[row++] = m.steady_state_error / c.steady_state_error_max_m - upper;
    if (c.command_limit) g[row++] = m.peak_input / *c.command_limit - upper;
  } else {
    // Every row is the maximum over its window's samples (one sample when window_samples_ is
    // 1); the limits are positive, so the maximum of the scaled rows is the scaled maximum.
    const double x_ref = travel_m_;
    const Eigen::Index n = e.position_m.size();
    const int w = window_samples_;
    const auto at = [&](const Eigen::VectorXd& v, int k) { return v[SeriesIndex(k, n)]; };
    for (int a = 0; a < num_sampled_; a += w) {
      const int b = std::min(a + w, num_sampled_);
      const double y = at(e.position_m, ArgMaxSample(e.position_m, a, b, 1.0));
      g[row++] = y / ((1.0 + c.overshoot_fraction_max) * x_ref) - upper;
    }
    for (int a = first_settled_sample_; a < num_sampled_; a += w) {
      const WindowExtremes k = ArgExtremeSamples(e.position_m, a, std::min(a + w, num_sampled_));
      const double high = at(e.position_m, k.high) - x_ref;
      const double low = at(e.position_m, k.low) - x_ref;
      g[row++] = high / c.settling_band_m - upper;
      g[row++] = -low / c.settling_band_m - upper;
    }
    g[row++] = std::abs(e.position_m[n - 1] - x_ref) / c.steady_state_error_max_m - upper;
    if (c.command_limit) {
      for (int a = 0; a < num_sampled_; a += w) {
        const WindowExtremes k = ArgExtremeSamples(e.command, a, std::min(a + w, num_sampled_));
        const double high = at(e.command, k.high);
        const double low = at(e.command, k.low);
        g[row++] = high / *c.command_limit - upper;
        g[row++] = -low / *c.command_limit - upper;
      }
    }
  }
  if (c.phase_margin_deg_min) {
    const double pm = e.margins ? e.margins->phase_margin_deg : -kInfinity;
    g[row++] = lower - std::min(pm, 1e3) / *c.phase_margin_deg_min;
  }
  if (c.gain_margin_db_min) {
    const double gm = e.margins ? e.margins->gain_margin_db : -kInfinity;
    g[row++] = lower - std::min(gm, 1e3) / *c.gain_margin_db_min;
  }
}

ProblemEvaluation TuningProblem::EvaluateDesign(const Eigen::Ref<const Eigen::VectorXd>& design_x) {
  Require(design_x.size() == config_.design.num_free(),
          "TuningProblem::EvaluateDesign: design_x has size " + std::to_string(design_x.size()) +
              ", expected " + std::to_string(config_.design.num_free()));
  ProblemEvaluation out;
  out.constraints.resize(num_design_constraints());
  int row = 0;
  out.objective = 0.0;
  for (const DesignEvaluation& e : EvaluateOnEveryModel(design_x)) {
    out.objective = std::max(out.objective, ObjectiveMetric(e) / objective_reference_);
    AppendConstraints(e, out.constraints, row);
  }
  return out;
}

ProblemEvaluation TuningProblem::Evaluate(const Eigen::VectorXd& x) {
  ProblemEvaluation out;
  out.constraints.resize(num_constraints_);
  const Eigen::VectorXd design_x = DesignPart(x);
  int row = 0;
  double worst = 0.0;
  std::vector<double> relative(evaluators_.size());
  const std::vector<DesignEvaluation> evaluations = EvaluateOnEveryModel(design_x);
  for (std::size_t i = 0; i < evaluators_.size(); ++i) {
    const DesignEvaluation& e = evaluations[i];
    relative[i] = ObjectiveMetric(e) / objective_reference_;
    worst = std::max(worst, relative[i]);
    AppendConstraints(e, out.constraints, row);
  }
  if (epigraph_) {
    const double t = x[x.size() - 1];
    for (double f : relative) out.constraints[row++] = f - t;
    out.objective = t;
  } else {
    out.objective = worst;
  }
  return out;
}

std::vector<DesignEvaluation> TuningProblem::EvaluateInDetail(const Eigen::VectorXd& x) const {
  std::vector<DesignEvaluation> out;
  const Eigen::VectorXd design_x = x.head(config_.design.num_free());
  for (const StateSpace& plant : plants_) {
    const DesignEvaluator evaluator(plant, design_model_, spec_, detailed_options_);
    out.push_back(EvaluateOn(evaluator, design_x));
  }
  return out;
}

std::vector<std::string> TuningProblem::ConstraintNames() const {
  std::vector<std::string> names;
  const TuningConstraints& c = config_.constraints;
  for (const std::string& label : labels_) {
    if (config_.formulation == ConstraintFormulation::kMetrics) {
      names.push_back(label + ": settling band from the deadline on");
      names.push_back(label + ": overshoot");
      names.push_back(label + ": steady-state error");
      if (c.command_limit) names.push_back(label + ": peak command");
    } else {
      // "sample 17" per sample; "samples 100-199" (constraint samples, inclusive) per window.
      const int w = window_samples_;
      const auto where = [&](int a) {
        const int b = std::min(a + w, num_sampled_);
        return b - a == 1 ? " sample " + std::to_string(a)
                          : " samples " + std::to_string(a) + "-" + std::to_string(b - 1);
      };
      for (int a = 0; a < num_sampled_; a += w) names.push_back(label + ": overshoot" + where(a));
      for (int a = first_settled_sample_; a < num_sampled_; a += w) {
        names.push_back(label + ": band upper" + where(a));
        names.push_back(label + ": band lower" + where(a));
      }
      names.push_back(label + ": steady-state error");
      if (c.command_limit) {
        for (int a = 0; a < num_sampled_; a += w) {
          names.push_back(label + ": command upper" + where(a));
          names.push_back(label + ": command lower" + where(a));
        }
      }
    }
    if (c.phase_margin_deg_min) names.push_back(label + ": phase margin");
    if (c.gain_margin_db_min) names.push_back(label + ": gain margin");
  }
  if (epigraph_) {
    for (const std::string& label : labels_) names.push_back(label + ": epigraph");
  }
  return names;
}

// ---- exact gradients ----
// Every row below is the derivative of the same row of ObjectiveMetric / AppendConstraints,
// through the sensitivities of the sampled response (design_sensitivity.h) along the free
// coordinates (design_directions.h).

DesignSensitivity TuningProblem::SensitivityOn(
    const DesignEvaluator& evaluator, const Eigen::Ref<const Eigen::VectorXd>& design_x) const {
  if (config_.design.controller() == ControllerKind::kPd) {
    return EvaluatePdSensitivity(evaluator, config_.design.ToPdGains(design_x),
                                 PdGainDirections(config_.design, design_x));
  }
  return EvaluateFrlqSensitivity(evaluator, config_.design.ToWeights(design_x),
                                 FrlqWeightDirections(config_.design, design_x));
}

Eigen::VectorXd TuningProblem::ObjectiveMetricGradient(const DesignSensitivity& s,
                                                       double sample_time_s) const {
  const Eigen::Index P = s.d_position.cols();
  switch (config_.objective) {
    case TuningObjective::kFeedbackDisturbance:
      return s.d_position_disturbance_response_m;
    case TuningObjective::kForwardDisturbance:
      return s.d_forward_disturbance_response_m;
    case TuningObjective::kPeakCommand:
      return s.d_peak_input;
    case TuningObjective::kTrackingError: {
      // ISE by the trapezoid rule on the samples (ObjectiveMetric): d/dp of 0.5 (a^2 + b^2) dt.
      const Eigen::VectorXd& y = s.value.position_m;
      Eigen::VectorXd g = Eigen::VectorXd::Zero(P);
      for (Eigen::Index k = 1; k < y.size(); ++k) {
        g += sample_time_s * ((y[k - 1] - travel_m_) * s.d_position.row(k - 1).transpose() +
                              (y[k] - travel_m_) * s.d_position.row(k).transpose());
      }
      return g;
    }
    case TuningObjective::kSettlingTime:
      return SettlingTimeGradient(s, sample_time_s);
  }
  return Eigen::VectorXd::Constant(P, std::numeric_limits<double>::quiet_NaN());
}

// The settling time ObjectiveMetric reads is StepMetricsAccumulator's (step_metrics.cc): with k
// the last sample outside |y - x_ref| <= band (the evaluator's band, spec.settling_band_m) and
// e_j = y_j - x_ref, it is t_s = t_k + f (t_{k+1} - t_k), f = (e_k - edge)/(e_k - e_{k+1}), edge
// = +-band on e_k's side (the sign of the step cancels in f). With k fixed, t_s is a smooth
// function of e_k and e_{k+1} (e_k - e_{k+1} > 0 in magnitude: one is outside, one inside), so
//   dt_s = (t_{k+1} - t_k) [(edge - e_{k+1}) de_k + (e_k - edge) de_{k+1}] / (e_k - e_{k+1})^2,
// the implicit-function derivative of the interpolated crossing, exactly that of the computed
// value. Where k changes (a sample crosses the edge) t_s is continuous (f -> 0 at t_k from one
// side, f -> 1 at t_k from the other) with a kink: the derivative above is the current k's, a
// one-sided (generalized) one at the kink. Where a lobe of the response touches the band from
// inside, k jumps to a later lobe and t_s jumps: no derivative exists there; the current k's is
// returned (the derivative of the branch the evaluation is on). Inside from the first sample:
// t_s = t_0, gradient 0. Not settled within the horizon: ObjectiveMetric's fallback
// horizon (1 + |e_N| / band_c) (band_c = constraints.settling_band_m), smooth there since
// |e_N| > band > 0: d = horizon sign(e_N) de_N / band_c. The jump between the two branches (when
// the last sample leaves the band) has no derivative either.
Eigen::VectorXd TuningProblem::SettlingTimeGradient(const DesignSensitivity& s,
                                                    double sample_time_s) const {
  const DesignEvaluation& e = s.value;
  const Eigen::VectorXd& y = e.position_m;
  const Eigen::Index n = y.size();
  const Eigen::Index P = s.d_position.cols();
  Require(n >= 2 && s.d_position.rows() == n,
          "TuningProblem: the settling-time gradient needs the recorded step response");
  const double target = e.step.target;
  if (!e.step.settling_time_absolute_s) {
    const double sgn = y[n - 1] - target > 0.0 ? 1.0 : -1.0;
    return (e.step.horizon_s * sgn / config_.constraints.settling_band_m) *
           s.d_position.row(n - 1).transpose();
  }
  const double band = spec_.settling_band_m;
  Eigen::Index k = -1;  // the last sample outside the band (same test as the accumulator)
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    if (std::abs(y[j] - target) > band) {
      k = j;
      break;
    }
  }
  if (k < 0) return Eigen::VectorXd::Zero(P);
  Require(k + 1 < n, "TuningProblem: settled response outside the band at its last sample");
  const double e0 = y[k] - target, e1 = y[k + 1] - target;
  const double edge = e0 > 0.0 ? band : -band;
  // The evaluator's sample times are j T (design_evaluator.cc).
  const double dt =
      static_cast<double>(k + 1) * sample_time_s - static_cast<double>(k) * sample_time_s;
  const double scale = dt / ((e0 - e1) * (e0 - e1));
  return scale * ((edge - e1) * s.d_position.row(k).transpose() +
                  (e0 - edge) * s.d_position.row(k + 1).transpose());
}

void TuningProblem::AppendConstraintGradients(const DesignSensitivity& s, Eigen::MatrixXd& J,
                                              int& row) const {
  const TuningConstraints& c = config_.constraints;
  const int rows = ConstraintsPerModel();
  const Eigen::Index nd = config_.design.num_free();
  if (!s.ok) {
    J.block(row, 0, rows, nd).setConstant(std::numeric_limits<double>::quiet_NaN());
    row += rows;
    return;
  }
  const DesignEvaluation& e = s.value;
  // Row vectors (1 x nd) straight into J: no temporary per row (the sampled formulation has
  // thousands of rows).
  const auto set = [&](const auto& g) { J.row(row++).head(nd) = g; };
  const auto sign = [](double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); };
  if (config_.formulation == ConstraintFormulation::kMetrics) {
    set(s.d_settling_envelope_m.transpose() / c.settling_band_m);
    set(s.d_overshoot_fraction.transpose() / c.overshoot_fraction_max);
    set(s.d_steady_state_error.transpose() / c.steady_state_error_max_m);
    if (c.command_limit) set(s.d_peak_input.transpose() / *c.command_limit);
  } else {
    // The active sample of each window (the same ArgMaxSample as AppendConstraints, on the
    // same series): its row's derivative is the window's (generalized at ties).
    const double x_ref = travel_m_;
    const Eigen::Index n = e.position_m.size();
    const int w = window_samples_;
    const auto index = [&](const Eigen::VectorXd& v, int a, double sgn) {
      return SeriesIndex(ArgMaxSample(v, a, std::min(a + w, num_sampled_), sgn), n);
    };
    const double overshoot_scale = 1.0 / ((1.0 + c.overshoot_fraction_max) * x_ref);
    for (int a = 0; a < num_sampled_; a += w) {
      set(s.d_position.row(index(e.position_m, a, 1.0)) * overshoot_scale);
    }
    const auto extremes = [&](const Eigen::VectorXd& v, int a) {
      const WindowExtremes k = ArgExtremeSamples(v, a, std::min(a + w, num_sampled_));
      return std::pair<Eigen::Index, Eigen::Index>(SeriesIndex(k.high, n), SeriesIndex(k.low, n));
    };
    for (int a = first_settled_sample_; a < num_sampled_; a += w) {
      const auto [high, low] = extremes(e.position_m, a);
      set(s.d_position.row(high) / c.settling_band_m);
      set(s.d_position.row(low) / -c.settling_band_m);
    }
    set(s.d_position.row(n - 1) *
        (sign(e.position_m[n - 1] - x_ref) / c.steady_state_error_max_m));
    if (c.command_limit) {
      for (int a = 0; a < num_sampled_; a += w) {
        const auto [high, low] = extremes(e.command, a);
        set(s.d_command.row(high) / *c.command_limit);
        set(s.d_command.row(low) / -*c.command_limit);
      }
    }
  }
  // Margin rows: lower - min(margin, 1e3) / minimum (the clip has slope 0 above 1e3).
  const Eigen::RowVectorXd zero = Eigen::RowVectorXd::Zero(nd);
  if (c.phase_margin_deg_min) {
    const bool active = e.margins && e.margins->phase_margin_deg < 1e3;
    set(active ? Eigen::RowVectorXd(-s.d_phase_margin_deg.transpose() / *c.phase_margin_deg_min)
               : zero);
  }
  if (c.gain_margin_db_min) {
    const bool active = e.margins && e.margins->gain_margin_db < 1e3;
    set(active ? Eigen::RowVectorXd(-s.d_gain_margin_db.transpose() / *c.gain_margin_db_min)
               : zero);
  }
}

void TuningProblem::ComputeGradients(const Eigen::VectorXd& x) {
  Require(exact_gradients_, "TuningProblem: exact gradients are not available (" +
                                gradient_method_ + ")");
  if (has_gradient_cache_ && gradient_x_.size() == x.size() && gradient_x_ == x) return;
  const Eigen::VectorXd design_x = DesignPart(x);
  const Eigen::Index nd = config_.design.num_free();
  const Eigen::Index nv = num_variables();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(num_constraints_, nv);
  Eigen::VectorXd objective_gradient = Eigen::VectorXd::Zero(nv);
  std::vector<Eigen::VectorXd> relative_gradient(evaluators_.size());
  int row = 0;
  double worst = -kInfinity;
  Eigen::Index worst_model = 0;
  for (std::size_t i = 0; i < evaluators_.size(); ++i) {
    const DesignSensitivity s = SensitivityOn(*evaluators_[i], design_x);
    const double relative = ObjectiveMetric(s.value) / objective_reference_;
    relative_gradient[i] =
        s.ok ? Eigen::VectorXd(ObjectiveMetricGradient(s, evaluators_[i]->sample_time_s()) /
                               objective_reference_)
             : Eigen::VectorXd(Eigen::VectorXd::Constant(nd, std::numeric_limits<double>::quiet_NaN()));
    if (relative > worst) {
      worst = relative;
      worst_model = static_cast<Eigen::Index>(i);
    }
    AppendConstraintGradients(s, J, row);
  }
  if (epigraph_) {
    for (const Eigen::VectorXd& g : relative_gradient) {
      J.row(row).head(nd) = g.transpose();
      J(row, nv - 1) = -1.0;
      ++row;
    }
    objective_gradient[nv - 1] = 1.0;
  } else {
    objective_gradient.head(nd) = relative_gradient[worst_model];
  }
  gradient_x_ = x;
  objective_gradient_ = std::move(objective_gradient);
  constraint_jacobian_ = std::move(J);
  has_gradient_cache_ = true;
}

Eigen::VectorXd TuningProblem::ObjectiveGradient(const Eigen::VectorXd& x) {
  ComputeGradients(x);
  return objective_gradient_;
}

Eigen::MatrixXd TuningProblem::ConstraintJacobian(const Eigen::VectorXd& x) {
  ComputeGradients(x);
  return constraint_jacobian_;
}

}  // namespace frlq
