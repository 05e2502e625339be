#include "identify/frequency_fit.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/normal_prior.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <iomanip>
#include <map>
#include <memory>
#include <numbers>
#include <exception>
#include <random>
#include <tuple>
#include <sstream>

#include "core/input_error.h"

namespace frlq {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// A narrow feature for the per-feature damping test: a local maximum of |d ln H / d ln omega|
// of the model at a data point of at least this (a lightly damped pole or zero within ~1/10 of
// its frequency, or a damping ratio below ~0.05).
constexpr double kFeatureMinimumSlope = 10.0;
// Levenberg-Marquardt iterations of each re-fit of the profile-likelihood walk (the others
// re-fitted with one parameter pinned, warm-started from the previous probe). Enough to follow
// a valley a few sd from the fit; a re-fit stopped by it only bounds the profile from above.
constexpr int kProfileRefitIterations = 60;

std::string FormatNumber(double value, int precision = 4) {
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

bool IsFinite(double value) { return std::isfinite(value); }
bool IsFinite(const FitJet& value) { return ceres::isfinite(value); }

// Residuals of a group of frequency points (one point per block when a robust loss is used, so
// that the loss acts per point; all points in one block otherwise, so that the model is
// assembled once per evaluation). Evaluated by Ceres with doubles (no Jacobian requested) and
// with Jets (DynamicAutoDiffCostFunction).
class PointGroupCost {
 public:
  PointGroupCost(const FrequencyResponseModel* model, std::vector<ParameterScale> scales,
                 std::vector<double> omega, std::vector<std::complex<double>> inverse_data,
                 std::vector<double> weights, const FrequencyFitOptions& options)
      : model_(model),
        scales_(std::move(scales)),
        omega_(std::move(omega)),
        inverse_data_(std::move(inverse_data)),
        weights_(std::move(weights)),
        residual_type_(options.residual_type),
        phase_weight_(options.phase_weight) {}

  int num_residuals() const { return 2 * static_cast<int>(omega_.size()); }

  template <typename T>
  bool operator()(T const* const* theta, T* residuals) const {
    using std::atan2;
    using std::exp;
    using std::log;
    std::vector<T> p(scales_.size());
    for (std::size_t i = 0; i < scales_.size(); ++i) {
      p[i] = scales_[i] == ParameterScale::kLog ? exp(theta[0][i]) : theta[0][i];
    }
    const std::vector<Complex<T>> h = model_->Evaluate(p, omega_);
    if (h.size() != omega_.size()) return false;
    for (std::size_t k = 0; k < omega_.size(); ++k) {
      // q = H(p) / H_k, formed as H(p) * (1 / H_k) with the data inverse precomputed.
      const Complex<T> inverse{T(inverse_data_[k].real()), T(inverse_data_[k].imag())};
      const Complex<T> q = h[k] * inverse;
      const T w(weights_[k]);
      if (residual_type_ == ResidualType::kLogMagnitudePhase) {
        residuals[2 * k] = w * T(0.5) * log(q.re * q.re + q.im * q.im);
        residuals[2 * k + 1] = w * T(phase_weight_) * atan2(q.im, q.re);
      } else {
        // (H - H_k) / |H_k| = (q - 1) * H_k / |H_k|; its norm is |q - 1|, and rotating by the
        // data phase keeps real/imag meaningful as in-phase/quadrature errors.
        const double data_phase = -std::arg(inverse_data_[k]);
        const Complex<T> rotation{T(std::cos(data_phase)), T(std::sin(data_phase))};
        const Complex<T> e = (q - Complex<T>{T(1.0), T(0.0)}) * rotation;
        residuals[2 * k] = w * e.re;
        residuals[2 * k + 1] = w * e.im;
      }
      // A non-finite model value (e.g. a singular dynamic stiffness at these parameters) is an
      // evaluation failure: Ceres then shortens the step instead of using the numbers.
      if (!IsFinite(residuals[2 * k]) || !IsFinite(residuals[2 * k + 1])) return false;
    }
    return true;
  }

 private:
  const FrequencyResponseModel* model_;
  std::vector<ParameterScale> scales_;
  std::vector<double> omega_;
  std::vector<std::complex<double>> inverse_data_;
  std::vector<double> weights_;
  ResidualType residual_type_;
  double phase_weight_;
};

double ToTheta(double value, ParameterScale scale) {
  return scale == ParameterScale::kLog ? std::log(value) : value;
}
double FromTheta(double theta, ParameterScale scale) {
  return scale == ParameterScale::kLog ? std::exp(theta) : theta;
}
double LowerTheta(const FitParameter& p) {
  if (p.scale == ParameterScale::kLog) {
    return p.lower > 0.0 ? std::log(p.lower) : -std::numeric_limits<double>::infinity();
  }
  return p.lower;
}
double UpperTheta(const FitParameter& p) {
  return p.scale == ParameterScale::kLog ? std::log(p.upper) : p.upper;
}

// Orders specs by model parameter order; throws InputError for unknown, missing or duplicate
// names and for inconsistent bounds.
std::vector<FitParameter> OrderParameters(const std::vector<std::string>& names,
                                          const std::vector<FitParameter>& parameters) {
  std::map<std::string, const FitParameter*> by_name;
  for (const auto& p : parameters) {
    if (std::find(names.begin(), names.end(), p.name) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError("", "parameters." + p.name, p.name,
                       "a parameter of the model (one of: " + list + ")");
    }
    if (!by_name.emplace(p.name, &p).second) {
      throw InputError("", "parameters." + p.name, p.name, "each parameter listed once");
    }
    const std::string where = "parameters." + p.name;
    if (!(p.lower < p.upper) || std::isnan(p.lower) || std::isnan(p.upper)) {
      throw InputError("", where, FormatNumber(p.lower) + " .. " + FormatNumber(p.upper),
                       "lower bound < upper bound");
    }
    if (!std::isfinite(p.initial) || p.initial < p.lower || p.initial > p.upper) {
      throw InputError("", where + ".initial", FormatNumber(p.initial),
                       "a finite initial value within [" + FormatNumber(p.lower) + ", " +
                           FormatNumber(p.upper) + "]");
    }
    if (p.scale == ParameterScale::kLog && (p.lower < 0.0 || !(p.initial > 0.0))) {
      throw InputError("", where, FormatNumber(p.initial),
                       "a positive initial value and a lower bound >= 0 (log scale)");
    }
  }
  std::vector<FitParameter> ordered;
  for (const auto& n : names) {
    const auto it = by_name.find(n);
    if (it == by_name.end()) {
      throw InputError("", "parameters", "", "a specification for model parameter '" + n + "'");
    }
    ordered.push_back(*it->second);
  }
  return ordered;
}

// "K^1 * a^-1" for log parameters, "1*K - 0.5*a" when linear ones take part.
std::string CombinationName(const std::vector<double>& direction,
                            const std::vector<FitParameter>& specs) {
  double largest = 0.0;
  for (double v : direction) largest = std::max(largest, std::abs(v));
  bool all_log = true;
  for (std::size_t j = 0; j < direction.size(); ++j) {
    if (std::abs(direction[j]) / largest >= 0.05 && specs[j].scale != ParameterScale::kLog) {
      all_log = false;
    }
  }
  std::string out;
  for (std::size_t j = 0; j < direction.size(); ++j) {
    const double e = direction[j] / largest;
    if (std::abs(e) < 0.05) continue;
    const std::string exponent = FormatNumber(std::round(e * 100.0) / 100.0, 3);
    if (all_log) {
      out += (out.empty() ? "" : " * ") + specs[j].name + "^" + exponent;
    } else {
      out += (out.empty() ? "" : " + ") + exponent + "*" + specs[j].name;
    }
  }
  return out;
}

bool NearBound(double theta, double lower, double upper) {
  const double tolerance = 1e-6 * std::max(1.0, std::abs(theta));
  return (std::isfinite(lower) && theta - lower < tolerance) ||
         (std::isfinite(upper) && upper - theta < tolerance);
}

std::string BandDescription(const FrequencyData& data) {
  if (data.size() == 0) return "";
  const double to_hz = 1.0 / (2.0 * std::numbers::pi);
  return FormatNumber(data.omega_rad_s.front() * to_hz, 3) + "-" +
         FormatNumber(data.omega_rad_s.back() * to_hz, 3) + " Hz (" +
         FormatNumber(data.omega_rad_s.front(), 3) + "-" + FormatNumber(data.omega_rad_s.back(), 3) +
         " rad/s)";
}

}  // namespace

std::string ToString(FitStatus status) {
  switch (status) {
    case FitStatus::kOk:
      return "ok";
    case FitStatus::kFitInadequate:
      return "fit_inadequate";
    case FitStatus::kAtBound:
      return "at_bound";
    case FitStatus::kNoConvergence:
      return "no_convergence";
    case FitStatus::kFailure:
      return "failure";
  }
  return "unknown";
}

const char* ToString(FitProgress::Stage stage) {
  switch (stage) {
    case FitProgress::Stage::kSearch:
      return "search";
    case FitProgress::Stage::kPriorPolish:
      return "final polish";
    case FitProgress::Stage::kIdentifiability:
      return "identifiability";
  }
  return "?";
}

std::string FormatFitProgress(const FitProgress& progress) {
  std::ostringstream out;
  if (progress.stage == FitProgress::Stage::kSearch) {
    out << "start " << progress.start + 1 << "/" << progress.num_starts << " round "
        << progress.round + 1;
  } else {
    out << ToString(progress.stage);
  }
  out << "  iter " << progress.iterations;
  if (std::isfinite(progress.cost)) out << "  cost " << std::scientific << std::setprecision(3)
                                        << progress.cost;
  if (std::isfinite(progress.best_cost)) {
    out << "  best " << std::scientific << std::setprecision(3) << progress.best_cost;
  }
  out << std::fixed << std::setprecision(1) << "  " << progress.elapsed_s << " s";
  return out.str();
}

std::string ToString(FitTermination termination) {
  switch (termination) {
    case FitTermination::kConverged:
      return "converged";
    case FitTermination::kNoConvergence:
      return "no_convergence";
    case FitTermination::kFailure:
      return "failure";
  }
  return "unknown";
}

bool FrequencyFitOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& field, double value, const std::string& constraint) {
    if (error) *error = field + " = " + FormatNumber(value) + ": must be " + constraint;
    return false;
  };
  if (!(phase_weight > 0.0) || !std::isfinite(phase_weight)) {
    return fail("phase_weight", phase_weight, "finite and > 0");
  }
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) {
    return fail("loss_scale", loss_scale, "finite and > 0");
  }
  if (num_starts < 1) return fail("num_starts", num_starts, ">= 1");
  if (!(start_spread > 0.0)) return fail("start_spread", start_spread, "> 0");
  if (max_iterations < 1) return fail("max_iterations", max_iterations, ">= 1");
  if (final_polish_max_iterations < 1) {
    return fail("final_polish_max_iterations", final_polish_max_iterations, ">= 1");
  }
  if (!(function_tolerance > 0.0)) return fail("function_tolerance", function_tolerance, "> 0");
  if (!(parameter_tolerance > 0.0)) return fail("parameter_tolerance", parameter_tolerance, "> 0");
  if (!(gradient_tolerance > 0.0)) return fail("gradient_tolerance", gradient_tolerance, "> 0");
  if (!(relative_singular_value_threshold > 0.0 && relative_singular_value_threshold < 1.0)) {
    return fail("relative_singular_value_threshold", relative_singular_value_threshold,
                "in (0, 1)");
  }
  if (!(maximum_determined_sd > 0.0)) {
    return fail("maximum_determined_sd", maximum_determined_sd, "> 0");
  }
  if (!(minimum_rms_sensitivity >= 0.0)) {
    return fail("minimum_rms_sensitivity", minimum_rms_sensitivity, ">= 0");
  }
  if (!(prior_weight >= 0.0) || !std::isfinite(prior_weight)) {
    return fail("prior_weight", prior_weight, "finite and >= 0");
  }
  if (!(global_scan_factor > 1.0) || !std::isfinite(global_scan_factor)) {
    return fail("global_scan_factor", global_scan_factor, "finite and > 1");
  }
  if (!(global_scan_step >= 0.0)) return fail("global_scan_step", global_scan_step, ">= 0");
  if (global_scan_max_points < 3) {
    return fail("global_scan_max_points", global_scan_max_points, ">= 3");
  }
  if (global_scan_rounds < 1) return fail("global_scan_rounds", global_scan_rounds, ">= 1");
  if (!(noise_level >= 0.0) || !std::isfinite(noise_level)) {
    return fail("noise_level", noise_level, "finite and >= 0");
  }
  if (!(residual_floor > 0.0)) return fail("residual_floor", residual_floor, "> 0");
  if (!(adequacy_threshold == 0.0 || adequacy_threshold > 1.0)) {
    return fail("adequacy_threshold", adequacy_threshold, "0 (automatic) or > 1");
  }
  if (!(local_adequacy_threshold > std::max(adequacy_threshold, 1.0))) {
    return fail("local_adequacy_threshold", local_adequacy_threshold,
                "> adequacy_threshold (" + FormatNumber(adequacy_threshold) + ")");
  }
  if (adequacy_window < 3) return fail("adequacy_window", adequacy_window, ">= 3");
  if (!(resonance_test_level >= 0.0 && resonance_test_level < 1.0)) {
    return fail("resonance_test_level", resonance_test_level, "in [0, 1) (0: off)");
  }
  if (!(confirmation_step > 0.0)) return fail("confirmation_step", confirmation_step, "> 0");
  if (!(profile_step >= 0.0) || !std::isfinite(profile_step)) {
    return fail("profile_step", profile_step, "finite and >= 0");
  }
  if (!(profile_level > 0.0) || !std::isfinite(profile_level)) {
    return fail("profile_level", profile_level, "finite and > 0");
  }
  if (!(outlier_threshold == 0.0 || (outlier_threshold > 2.0 && std::isfinite(outlier_threshold)))) {
    return fail("outlier_threshold", outlier_threshold, "0 (off) or finite and > 2");
  }
  if (!(identifiability_component_threshold > 0.0 && identifiability_component_threshold < 1.0)) {
    return fail("identifiability_component_threshold", identifiability_component_threshold,
                "in (0, 1)");
  }
  return true;
}

std::string FrequencyFitSummary::BriefReport() const {
  std::ostringstream out;
  out << "Frequency fit: optimizer " << ToString(termination) << " (best of " << num_starts << " starts: #"
      << best_start << ", " << num_converged_starts << " converged), cost " << initial_cost
      << " -> " << final_cost << ", " << num_iterations << " iterations, "
      << FormatNumber(total_time_s * 1e3, 3) << " ms";
  if (!message.empty()) out << "; " << message;
  return out.str();
}

std::string FrequencyFitSummary::FullReport() const {
  std::ostringstream out;
  out << BriefReport() << "\n";
  out << "Covariance: " << (covariance_computed ? "computed" : "not computed");
  if (!covariance_message.empty()) out << " (" << covariance_message << ")";
  out << "\n\nCeres report of the best start:\n" << ceres_full_report << "\n";
  return out.str();
}

std::vector<std::pair<std::string, double>> FrequencyFitResult::Values() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& p : parameters) out.emplace_back(p.name, p.value);
  return out;
}

std::vector<PointResidual> CompareFrequencyResponse(const FrequencyResponseModel& model,
                                                    const FrequencyData& data,
                                                    const std::vector<double>& parameters) {
  const std::vector<Complex<double>> h = model.Evaluate(parameters, data.omega_rad_s);
  Require(h.size() == data.size(), "CompareFrequencyResponse: model returned wrong size");
  std::vector<PointResidual> points(data.size());
  for (std::size_t k = 0; k < data.size(); ++k) {
    PointResidual& p = points[k];
    p.omega_rad_s = data.omega_rad_s[k];
    p.data = {data.response[k].real(), data.response[k].imag()};
    p.model = h[k];
    p.weight = data.weights[k];
    const std::complex<double> model_value(h[k].re, h[k].im);
    const std::complex<double> ratio = model_value / data.response[k];
    p.magnitude_error_db = 20.0 * std::log10(std::abs(ratio));
    p.phase_error_deg = std::arg(ratio) * kRadToDeg;
    p.data_magnitude_db = 20.0 * std::log10(std::abs(data.response[k]));
    p.data_phase_deg = data.phase_unwrapped_rad[k] * kRadToDeg;
    p.model_magnitude_db = 20.0 * std::log10(std::abs(model_value));
    p.model_phase_deg = p.data_phase_deg + p.phase_error_deg;
  }
  return points;
}

namespace {

// Everything one fit needs to build its Ceres problems.
// Forwards the fit's state to FrequencyFitOptions::progress. As a Ceres iteration callback it
// keeps an exception of that function from crossing Ceres: the solve is aborted, and the caller
// rethrows it (RethrowIfFailed) once Ceres has returned.
class ProgressTracker : public ceres::IterationCallback {
 public:
  ProgressTracker(const FrequencyFitOptions& options,
                  std::chrono::steady_clock::time_point start_time)
      : callback_(options.progress), start_time_(start_time) {
    state_.num_starts = options.num_starts;
  }

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0) ++state_.iterations;  // iteration 0 is the starting point
    state_.cost = summary.cost;
    return Report() ? ceres::SOLVER_CONTINUE : ceres::SOLVER_ABORT;
  }
  /// Registers this tracker on `options` when there is a callback (none: Ceres runs as before).
  void AddTo(ceres::Solver::Options* options) {
    if (callback_) options->callbacks.push_back(this);
  }
  /// A stage change (or a new scan round): reported at once; throws what the callback threw.
  void Enter(FitProgress::Stage stage, int start, int round, double cost) {
    state_.stage = stage;
    state_.start = start;
    state_.round = round;
    state_.cost = cost;
    Report();
    RethrowIfFailed();
  }
  void FinishStart(double final_cost) {
    if (final_cost < state_.best_cost) state_.best_cost = final_cost;
  }
  void RethrowIfFailed() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  bool Report() {
    if (!callback_ || error_) return !error_;
    try {
      state_.elapsed_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
      callback_(state_);
      return true;
    } catch (...) {
      error_ = std::current_exception();
      return false;
    }
  }

  std::function<void(const FitProgress&)> callback_;
  std::chrono::steady_clock::time_point start_time_;
  FitProgress state_;
  std::exception_ptr error_;
};

// The affine set {x : u'x = u'x_0} as a Ceres manifold (tangent: an orthonormal basis W of the
// complement of the unit vector u): a re-fit on it is the profile along u, exactly, with the
// Levenberg-Marquardt scaling of the free directions untouched (a stiff penalty on u'x
// instead dominated that scaling and stalled the re-fits at several tens of residual
// variances above the profile).
class OrthogonalComplementManifold : public ceres::Manifold {
 public:
  explicit OrthogonalComplementManifold(const Eigen::VectorXd& u) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd(u.normalized()));
    basis_ = Eigen::MatrixXd(qr.householderQ()).rightCols(u.size() - 1);
  }
  int AmbientSize() const override { return static_cast<int>(basis_.rows()); }
  int TangentSize() const override { return static_cast<int>(basis_.cols()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Eigen::Map<Eigen::VectorXd>(x_plus_delta, AmbientSize()) =
        Eigen::Map<const Eigen::VectorXd>(x, AmbientSize()) +
        basis_ * Eigen::Map<const Eigen::VectorXd>(delta, TangentSize());
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        jacobian, AmbientSize(), TangentSize()) = basis_;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Eigen::VectorXd>(y_minus_x, TangentSize()) =
        basis_.transpose() * (Eigen::Map<const Eigen::VectorXd>(y, AmbientSize()) -
                              Eigen::Map<const Eigen::VectorXd>(x, AmbientSize()));
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        jacobian, TangentSize(), AmbientSize()) = basis_.transpose();
    return true;
  }

 private:
  Eigen::MatrixXd basis_;  // p x (p - 1), orthonormal columns
};

struct FitSetup {
  ProgressTracker* progress = nullptr;  // never null inside FitFrequencyResponse
  const FrequencyResponseModel* model = nullptr;
  const FrequencyData* data = nullptr;
  std::vector<FitParameter> specs;
  std::vector<ParameterScale> scales;
  const FrequencyFitOptions* options = nullptr;
  std::vector<double> lower, upper, theta0;
  int p = 0;
  int data_residuals = 0;  // 2 per point
  int progress_start = 0;  // the start SearchFrom works on (for the progress report)
};

// A Ceres problem over one parameter block `theta` (p values): the data residuals (with the
// robust loss `loss`), optionally a prior A (theta - mean) (mean: `prior_mean`, or theta0 when
// that is empty), and the bounds.
std::unique_ptr<ceres::Problem> MakeProblem(const FitSetup& setup, double* theta,
                                            const Eigen::MatrixXd& prior, bool with_bounds,
                                            RobustLoss loss,
                                            const std::vector<double>& prior_mean = {}) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  auto problem = std::make_unique<ceres::Problem>(problem_options);
  const FrequencyData& data = *setup.data;
  const FrequencyFitOptions& options = *setup.options;
  const auto add_group = [&](std::size_t first, std::size_t count) {
    std::vector<double> omega(data.omega_rad_s.begin() + first,
                              data.omega_rad_s.begin() + first + count);
    std::vector<std::complex<double>> inverse;
    for (std::size_t k = first; k < first + count; ++k) inverse.push_back(1.0 / data.response[k]);
    std::vector<double> weights(data.weights.begin() + first, data.weights.begin() + first + count);
    auto* functor = new PointGroupCost(setup.model, setup.scales, std::move(omega),
                                       std::move(inverse), std::move(weights), options);
    auto* cost = new ceres::DynamicAutoDiffCostFunction<PointGroupCost, kFitJetStride>(functor);
    cost->AddParameterBlock(setup.p);
    cost->SetNumResiduals(functor->num_residuals());
    ceres::LossFunction* loss_function = nullptr;
    if (loss == RobustLoss::kHuber) loss_function = new ceres::HuberLoss(options.loss_scale);
    if (loss == RobustLoss::kCauchy) loss_function = new ceres::CauchyLoss(options.loss_scale);
    problem->AddResidualBlock(cost, loss_function, theta);
  };
  if (loss == RobustLoss::kNone) {
    add_group(0, data.size());
  } else {
    for (std::size_t k = 0; k < data.size(); ++k) add_group(k, 1);
  }
  if (prior.rows() > 0) {
    Eigen::VectorXd mean(setup.p);
    for (int i = 0; i < setup.p; ++i) {
      mean[i] = prior_mean.empty() ? setup.theta0[i] : prior_mean[i];
    }
    problem->AddResidualBlock(new ceres::NormalPrior(prior, mean), nullptr, theta);
  }
  if (with_bounds) {
    for (int i = 0; i < setup.p; ++i) {
      if (std::isfinite(setup.lower[i])) problem->SetParameterLowerBound(theta, i, setup.lower[i]);
      if (std::isfinite(setup.upper[i])) problem->SetParameterUpperBound(theta, i, setup.upper[i]);
    }
  }
  return problem;
}

ceres::Solver::Options SolverOptions(const FrequencyFitOptions& options) {
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  return solver_options;
}

// Cost (Ceres units: half the sum of squares) at `values`, written into the block `theta`;
// +infinity when the model cannot be evaluated there.
double CostAt(ceres::Problem& problem, std::vector<double>& theta,
              const std::vector<double>& values) {
  theta = values;
  double cost = 0.0;
  ceres::Problem::EvaluateOptions evaluate_options;
  evaluate_options.num_threads = 1;
  if (!problem.Evaluate(evaluate_options, &cost, nullptr, nullptr, nullptr)) {
    return std::numeric_limits<double>::infinity();
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

double MedianLogSpacing(const FrequencyData& data) {
  std::vector<double> spacing;
  for (std::size_t k = 1; k < data.size(); ++k) {
    spacing.push_back(std::log(data.omega_rad_s[k] / data.omega_rad_s[k - 1]));
  }
  if (spacing.empty()) return 0.05;
  std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
  return spacing[spacing.size() / 2];
}

// One Gauss-Seidel sweep of 1-D grid scans from `theta_start` (cost `cost_start`); returns the
// improved point and its cost. A move needs a relative cost decrease of 1e-6: flat directions
// (undetermined parameters) are not dragged around by rounding.
std::pair<std::vector<double>, double> ScanSweep(const FitSetup& setup, ceres::Problem& problem,
                                                 std::vector<double>& theta,
                                                 std::vector<double> current, double cost,
                                                 double log_step, int* evaluations) {
  const FrequencyFitOptions& options = *setup.options;
  for (int i = 0; i < setup.p; ++i) {
    double lo, hi, step;
    if (setup.scales[i] == ParameterScale::kLog) {
      const double half = std::log(options.global_scan_factor);
      lo = current[i] - half;
      hi = current[i] + half;
      step = std::max(log_step, 2.0 * half / options.global_scan_max_points);
    } else {
      const double half = (options.global_scan_factor - 1.0) * std::max(std::abs(current[i]), 1e-12);
      lo = current[i] - half;
      hi = current[i] + half;
      step = 2.0 * half / std::min(100, options.global_scan_max_points);
    }
    lo = std::max(lo, setup.lower[i]);
    hi = std::min(hi, setup.upper[i]);
    double best_value = current[i];
    double best_cost = cost;
    std::vector<double> trial = current;
    const int below = static_cast<int>(std::floor((current[i] - lo) / step));
    const int above = static_cast<int>(std::floor((hi - current[i]) / step));
    for (int k = -below; k <= above; ++k) {
      if (k == 0) continue;
      trial[i] = current[i] + k * step;
      const double c = CostAt(problem, theta, trial);
      ++*evaluations;
      if (c < best_cost) {
        best_cost = c;
        best_value = trial[i];
      }
    }
    // A move must gain at least one residual variance (0.5 s^2 in cost units, s^2 = 2 cost /
    // (N - p)): the noise alone makes flat directions (undetermined parameters) wander.
    const double significant =
        std::max(1e-6 * cost, cost / std::max(1, setup.data_residuals - setup.p));
    if (best_cost < cost - significant) {
      current[i] = best_value;
      cost = best_cost;
    }
  }
  return {current, cost};
}

struct StageResult {
  std::vector<double> theta;
  ceres::Solver::Summary summary;
  bool usable = false;
  bool converged = false;
  int rounds = 0;
};

// Polishes from `start`: LM, or the alternating global stage when enabled.
StageResult SearchFrom(const FitSetup& setup, ceres::Problem& problem, std::vector<double>& theta,
                       const std::vector<double>& start, int* evaluations) {
  const FrequencyFitOptions& options = *setup.options;
  ceres::Solver::Options solver_options = SolverOptions(options);
  setup.progress->AddTo(&solver_options);
  StageResult out;
  const double log_step = options.global_scan_step > 0.0 ? options.global_scan_step
                                                         : 0.5 * MedianLogSpacing(*setup.data);
  std::vector<double> current = start;
  double current_cost = CostAt(problem, theta, current);
  const int rounds =
      options.global_search == GlobalSearch::kCoordinateScan ? options.global_scan_rounds : 0;
  const auto polish = [&](const std::vector<double>& from) {
    theta = from;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    setup.progress->RethrowIfFailed();
    const bool usable = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
    return std::tuple{theta, summary, usable};
  };
  if (rounds == 0) {
    auto [t, summary, usable] = polish(current);
    out.theta = t;
    out.summary = summary;
    out.usable = usable;
    out.converged = usable && summary.termination_type == ceres::CONVERGENCE;
    return out;
  }
  for (int round = 0; round < rounds; ++round) {
    setup.progress->Enter(FitProgress::Stage::kSearch, setup.progress_start, round, current_cost);
    auto [scanned, scanned_cost] =
        ScanSweep(setup, problem, theta, current, current_cost, log_step, evaluations);
    if (round > 0 && !(scanned_cost < current_cost * (1.0 - 1e-6))) {
      // No single-coordinate move helps. Other valleys of a parameter's profile may still be
      // better once the others adapt: polish from the two best local minima of each profile
      // within 3 sd (4.5 s^2 in cost units) of the current cost.
      if (!out.usable || round + 1 >= rounds) break;
      const double s2 = 2.0 * current_cost / std::max(1, setup.data_residuals - setup.p);
      bool moved = false;
      for (int i = 0; i < setup.p && !moved; ++i) {
        if (setup.scales[i] != ParameterScale::kLog) continue;
        const double half = std::log(options.global_scan_factor);
        const double step = std::max(log_step, 2.0 * half / options.global_scan_max_points);
        const int count = static_cast<int>(std::floor(half / step));
        std::vector<std::pair<double, double>> profile;  // (theta_i, cost)
        std::vector<double> trial = current;
        for (int k = -count; k <= count; ++k) {
          trial[i] = current[i] + k * step;
          if (trial[i] < setup.lower[i] || trial[i] > setup.upper[i]) continue;
          profile.emplace_back(trial[i], k == 0 ? current_cost : CostAt(problem, theta, trial));
          if (k != 0) ++*evaluations;
        }
        std::vector<std::pair<double, double>> minima;  // (cost, theta_i)
        for (std::size_t k = 1; k + 1 < profile.size(); ++k) {
          if (std::abs(profile[k].first - current[i]) < 1.5 * step) continue;
          if (profile[k].second < profile[k - 1].second &&
              profile[k].second < profile[k + 1].second &&
              profile[k].second < current_cost + 4.5 * s2) {
            minima.emplace_back(profile[k].second, profile[k].first);
          }
        }
        std::sort(minima.begin(), minima.end());
        for (std::size_t m = 0; m < std::min<std::size_t>(2, minima.size()) && !moved; ++m) {
          trial = current;
          trial[i] = minima[m].second;
          auto [t, summary, usable] = polish(trial);
          if (usable && summary.final_cost < current_cost * (1.0 - 1e-9)) {
            out.theta = t;
            out.summary = summary;
            out.converged = summary.termination_type == ceres::CONVERGENCE;
            current = t;
            current_cost = summary.final_cost;
            moved = true;
          }
        }
      }
      ++out.rounds;
      if (!moved) break;
      continue;
    }
    auto [t, summary, usable] = polish(scanned);
    ++out.rounds;
    if (!usable) {
      if (!out.usable) out.summary = summary;
      break;
    }
    // The polish never ends above the scanned point (LM accepts only descents); a round that
    // does not beat the previous polish still moves the scan's start (coordinate descent).
    if (!out.usable || summary.final_cost < current_cost || round == 0) {
      out.theta = t;
      out.summary = summary;
      out.usable = true;
      out.converged = summary.termination_type == ceres::CONVERGENCE;
      current = t;
      current_cost = summary.final_cost;
    } else if (scanned_cost < current_cost) {
      current = scanned;
      current_cost = scanned_cost;
    }
  }
  // A parameter the search left at a bound it did not start at. Early polishes, with the modes
  // still misplaced, can push a friction whose share of a determined sum (b_m + r^2 b_L) the
  // data fix only weakly to its bound, where ln p has no gradient left (its effect vanishes
  // against its partner's): the scans and polishes cannot bring it back. With the other
  // parameters now right, a polish from its start value finds the interior minimum when there
  // is one; it is kept unless the bound is better by more than a residual variance.
  for (int attempt = 0; out.usable && attempt < 2; ++attempt) {
    std::vector<double> from = out.theta;
    bool any = false;
    for (int i = 0; i < setup.p; ++i) {
      if (NearBound(out.theta[i], setup.lower[i], setup.upper[i]) &&
          !NearBound(start[i], setup.lower[i], setup.upper[i])) {
        from[i] = start[i];
        any = true;
      }
    }
    if (!any) break;
    auto [t, summary, usable] = polish(from);
    const double s2 =
        2.0 * out.summary.final_cost / std::max(1, setup.data_residuals - setup.p);
    if (!usable || !(summary.final_cost <= out.summary.final_cost + 0.5 * s2)) break;
    out.theta = t;
    out.summary = summary;
    out.converged = summary.termination_type == ceres::CONVERGENCE;
  }
  return out;
}

// Weighted data residuals and their Jacobian in theta (robust loss applied, as Ceres sees them).
struct Linearisation {
  std::vector<double> residuals;
  Eigen::MatrixXd jacobian;
  double cost = 0.0;
};
Linearisation Linearise(ceres::Problem& data_problem) {
  Linearisation out;
  ceres::CRSMatrix crs;
  data_problem.Evaluate(ceres::Problem::EvaluateOptions(), &out.cost, &out.residuals, nullptr,
                        &crs);
  out.jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int idx = crs.rows[r]; idx < crs.rows[r + 1]; ++idx) {
      out.jacobian(r, crs.cols[idx]) = crs.values[idx];
    }
  }
  return out;
}

// Singular directions of J restricted to the free (not at-bound) parameters, embedded in the
// full p space.
struct DirectionAnalysis {
  std::vector<IdentifiabilityDirection> directions;
  Eigen::MatrixXd undetermined;  // p x k, unit columns
  Eigen::MatrixXd covariance;    // p x p, s^2 (J'J)^+ over the free parameters
  std::vector<bool> identifiable;
};

DirectionAnalysis AnalyseDirections(const FitSetup& setup, const Eigen::MatrixXd& jacobian,
                                    double s, const std::vector<bool>& at_bound,
                                    const std::string& band, ceres::Problem& data_problem,
                                    std::vector<double>& theta, const std::vector<double>& fit) {
  const FrequencyFitOptions& options = *setup.options;
  const int p = setup.p;
  std::vector<int> free;
  for (int i = 0; i < p; ++i) {
    if (!at_bound[i]) free.push_back(i);
  }
  DirectionAnalysis out;
  out.identifiable.assign(p, false);
  for (int i : free) out.identifiable[i] = true;
  out.covariance = Eigen::MatrixXd::Zero(p, p);
  out.undetermined = Eigen::MatrixXd::Zero(p, 0);
  if (free.empty()) return out;
  Eigen::MatrixXd J(jacobian.rows(), static_cast<Eigen::Index>(free.size()));
  for (std::size_t c = 0; c < free.size(); ++c) J.col(c) = jacobian.col(free[c]);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinV);
  const Eigen::VectorXd sigma = svd.singularValues();
  const Eigen::MatrixXd V = svd.matrixV();
  const double sigma_max = sigma.size() > 0 ? sigma(0) : 0.0;
  double weight_norm = 0.0;  // sqrt(sum of w_k^2): turns ||J v|| into an RMS per point
  for (double w : setup.data->weights) weight_norm += w * w;
  weight_norm = std::sqrt(weight_norm);
  const double base_cost = CostAt(data_problem, theta, fit);
  std::vector<Eigen::VectorXd> undetermined;
  for (int i = 0; i < static_cast<int>(free.size()); ++i) {
    IdentifiabilityDirection d;
    d.direction.assign(p, 0.0);
    int largest = 0;
    for (int j = 0; j < static_cast<int>(free.size()); ++j) {
      if (std::abs(V(j, i)) > std::abs(V(largest, i))) largest = j;
    }
    const double sign = V(largest, i) < 0.0 ? -1.0 : 1.0;
    Eigen::VectorXd full = Eigen::VectorXd::Zero(p);
    for (std::size_t j = 0; j < free.size(); ++j) {
      d.direction[free[j]] = sign * V(j, i);
      full[free[j]] = sign * V(j, i);
    }
    d.singular_value = sigma(i);
    d.relative_singular_value = sigma_max > 0.0 ? sigma(i) / sigma_max : 0.0;
    d.sd = sigma(i) > 0.0 ? s / sigma(i) : std::numeric_limits<double>::infinity();
    d.rms_sensitivity = sigma(i) / weight_norm;
    d.determined = d.relative_singular_value >= options.relative_singular_value_threshold &&
                   d.sd <= options.maximum_determined_sd &&
                   d.rms_sensitivity >= options.minimum_rms_sensitivity;
    std::string confirmation;
    if (!d.determined) {
      // Non-local confirmation: a finite step along the direction (both signs, within bounds).
      // The direction stays undetermined when the RMS change of the weighted residuals per
      // unit step stays below the sensitivity threshold and the step's sd-equivalent
      // (sqrt(2 dcost) / s / step) stays above 1 / maximum_determined_sd.
      // The data must bound the combination on BOTH sides: a one-sided wall (e.g. a stiffness
      // the band sees only as "not softer than ...", flat towards rigid) is a bound, not a
      // determination, so the smaller of the two changes decides.
      // With `refit`, the other directions are re-fitted at each step (u'theta pinned by a
      // stiff penalty, a few Levenberg-Marquardt iterations): a profile likelihood along u.
      // The straight step alone leaves the curved null set of a determined sum (the split
      // J_m / M_L at fixed J_m + r^2 M_L is a curve in theta; a step of 0.5 along its tangent
      // changes the sum by several of its sd), and it mixes the direction with a partner the
      // data fix only together with it (the split with the belt stiffness); both made an
      // undetermined split look "determined non-locally". The re-fit is run only when the
      // straight step claims a determination.
      double lowest = 0.0;  // lowest cost change of the last step_change, either side
      const auto step_change = [&](bool refit) {
        double least = std::numeric_limits<double>::infinity();
        lowest = 0.0;
        for (double sign_step : {-1.0, 1.0}) {
          std::vector<double> trial = fit;
          for (int j = 0; j < p; ++j) {
            trial[j] = std::clamp(fit[j] + sign_step * options.confirmation_step * full[j],
                                  setup.lower[j], setup.upper[j]);
          }
          if (trial == fit) continue;  // both sides clipped by a bound
          double c = CostAt(data_problem, theta, trial);
          if (refit) {
            std::vector<double> probe = trial;
            const Eigen::MatrixXd none(0, p);
            std::unique_ptr<ceres::Problem> pinned =
                MakeProblem(setup, probe.data(), none, false, options.loss);
            if (p > 1) pinned->SetManifold(probe.data(), new OrthogonalComplementManifold(full));
            ceres::Solver::Options refit_options = SolverOptions(options);
            refit_options.max_num_iterations = kProfileRefitIterations;
            ceres::Solver::Summary refit_summary;
            ceres::Solve(refit_options, pinned.get(), &refit_summary);
            if (refit_summary.IsSolutionUsable()) {
              c = std::min(c, CostAt(data_problem, theta, probe));
            }
          }
          least = std::min(least, std::isfinite(c) ? c - base_cost : 1e300);
          lowest = std::min(lowest, least);
        }
        if (!std::isfinite(least)) least = 0.0;
        return std::sqrt(2.0 * std::max(0.0, least)) / options.confirmation_step;
      };
      double change = step_change(false);
      const auto sd_large = [&] { return change <= 0.0 || s / change > options.maximum_determined_sd; };
      // The RMS criterion (an effect below any analyzer's repeatability, for noise-free data)
      // applies to the straight step; the re-fitted step is judged by the statistical one only:
      // on noise-free wide-band data the re-fit brings the friction split's effect below
      // minimum_rms_sensitivity but far above the residual floor, and calling it undetermined
      // let the prior move it until the fit was inadequate (5 x the floor).
      // A re-fit that ends clearly below the fit (by half a residual variance) shows a fit not
      // at the minimum of the profile along u (a search polish stopped on its parameter
      // tolerance while creeping along a curved valley, on noise-free data): the profile cannot
      // judge the direction then, and the straight step's verdict stands.
      const bool rms_ok = change / weight_norm < options.minimum_rms_sensitivity;
      if (!(rms_ok || sd_large())) {
        const double straight = change;
        change = step_change(true);
        if (lowest < -0.5 * s * s) change = straight;
      }
      const bool sd_ok = sd_large();
      if (!(rms_ok || sd_ok) && d.relative_singular_value >= options.relative_singular_value_threshold) {
        // The finite step shows an effect the local analysis missed: determined after all,
        // with the sd of the finite-difference sensitivity.
        d.determined = true;
        d.sd = s / change;
        confirmation = " (a finite step of " + FormatNumber(options.confirmation_step, 2) +
                       " shows it: determined non-locally)";
      } else {
        confirmation = "; confirmed by a finite step of " +
                       FormatNumber(options.confirmation_step, 2) + " in theta";
      }
    }
    d.combination = CombinationName(d.direction, setup.specs);
    const double normalised_sd = d.sd / std::abs(d.direction[free[largest]]);
    if (d.determined) {
      d.description = d.combination + " determined (sd " +
                      (setup.specs[free[largest]].scale == ParameterScale::kLog
                           ? FormatNumber(100.0 * normalised_sd, 3) + " % relative"
                           : FormatNumber(normalised_sd, 3)) +
                      ")" + confirmation;
    } else {
      d.description = d.combination + " not determined by the data (" + band +
                      "; relative singular value " + FormatNumber(d.relative_singular_value, 3) +
                      ", RMS sensitivity " + FormatNumber(d.rms_sensitivity, 3) + confirmation +
                      ")";
      for (int j = 0; j < p; ++j) {
        if (std::abs(d.direction[j]) > options.identifiability_component_threshold) {
          out.identifiable[j] = false;
        }
      }
      undetermined.push_back(full);
    }
    {
      // Each direction enters the covariance with its sd: a determined one with the sd the
      // verdict used (for one determined by the finite step, that step's: the local s / sigma_i
      // of a nearly flat curvature would be e^several); an undetermined one with
      // maximum_determined_sd, the least spread its verdict allows. Its local s / sigma_i (up to
      // 1e6 times the others) would leak through components below
      // identifiability_component_threshold and give parameters reported as determined sds of
      // e^several; leaving it out would let a determined parameter ignore how it trades with
      // one the data do not fix (a gain with the belt stiffness a low band cannot see).
      const double direction_sd = d.determined ? d.sd : options.maximum_determined_sd;
      out.covariance += direction_sd * direction_sd * full * full.transpose();
    }
    out.directions.push_back(d);
  }
  out.undetermined = Eigen::MatrixXd(p, static_cast<Eigen::Index>(undetermined.size()));
  for (std::size_t k = 0; k < undetermined.size(); ++k) out.undetermined.col(k) = undetermined[k];
  return out;
}

// Share of a parameter's own axis (squared cosine) inside the undetermined subspace above which
// the parameter is "loose": it varies on its own, and is reported as not identifiable rather
// than as a member of a combination. 0.75 (within 30 degrees): a belt stiffness the band bounds
// from one side only, mixed with the inertias by the local curvature at a finite stiffness
// (J_m^-0.25 * M_L^0.5 * k_belt^1, squared cosine 0.76), is loose; a genuine trade of two
// parameters (each axis at 45 degrees or more from the direction: squared cosine <= 0.5) is not.
constexpr double kLooseAxis = 0.75;

// The combinations the data fix inside the undetermined subspace span(U) (orthonormal columns,
// in theta), in the form the physics uses:
//  1. A loose parameter (above) is removed from the subspace (the subspace becomes the vectors
//     of span(U) with no component on it), repeatedly: it takes part in no combination.
//  2. A pair (a, b) of log-scale parameters forms a combination when what remains holds a
//     direction supported on the pair alone (off-pair components below
//     identifiability_component_threshold): along it the data trade a against b. A direction
//     over three or more parameters with no such pair gives no combination (its members are
//     reported not identifiable; the direction itself is listed).
//  3. Sum or product: along that direction v the sum p_a + c p_b is constant to first order for
//     c = -p_a v_a / (p_b v_b), a sum when c > 0 (the parameters trade in opposite senses, as
//     reflected inertias and frictions do); the product p_a^{v_b} p_b^{-v_a} is constant to
//     first order always. The form kept is the one whose null curve (the others at the fit)
//     changes the cost less over a finite step of confirmation_step in theta_a: a genuine power
//     law keeps the response along the straight line in theta, a sum along its curve.
//  4. The combination must be constant along the whole undetermined subspace (its gradient g in
//     theta with ||U'g|| <= identifiability_component_threshold ||g||); its sd is sqrt(g'Cg),
//     C the covariance over the determined directions.
std::vector<DeterminedCombination> FindCombinations(const FitSetup& setup,
                                                    const DirectionAnalysis& analysis,
                                                    ceres::Problem& data_problem,
                                                    std::vector<double>& theta,
                                                    const std::vector<double>& fit) {
  const FrequencyFitOptions& options = *setup.options;
  const double threshold = options.identifiability_component_threshold;
  const int p = setup.p;
  std::vector<DeterminedCombination> out;
  if (analysis.undetermined.cols() == 0) return out;
  const double base_cost = CostAt(data_problem, theta, fit);
  // 1. Loose parameters out of the subspace.
  Eigen::MatrixXd U = analysis.undetermined;
  std::vector<bool> loose(p, false);
  for (bool changed = true; changed && U.cols() > 0;) {
    changed = false;
    for (int j = 0; j < p && U.cols() > 0; ++j) {
      if (loose[j] || U.row(j).squaredNorm() < kLooseAxis) continue;
      loose[j] = true;
      changed = true;
      const Eigen::Index k = U.cols();
      if (k == 1) {
        U.resize(p, 0);
        break;
      }
      // Directions of R^k orthogonal to U'e_j span the vectors of span(U) nearly without e_j.
      const Eigen::VectorXd axis = U.row(j).transpose().normalized();
      const Eigen::HouseholderQR<Eigen::MatrixXd> axis_qr(axis);
      const Eigen::MatrixXd complement =
          (Eigen::MatrixXd(axis_qr.householderQ())).rightCols(k - 1);
      Eigen::MatrixXd reduced = U * complement;
      reduced.row(j).setZero();
      const Eigen::HouseholderQR<Eigen::MatrixXd> reduced_qr(reduced);
      U = Eigen::MatrixXd(reduced_qr.householderQ()).leftCols(k - 1);
    }
  }
  if (U.cols() == 0) return out;
  std::vector<int> members;
  for (int j = 0; j < p; ++j) {
    if (!loose[j] && setup.scales[j] == ParameterScale::kLog && U.row(j).norm() > threshold) {
      members.push_back(j);
    }
  }
  const Eigen::MatrixXd projector = Eigen::MatrixXd::Identity(p, p) -
                                    analysis.undetermined * analysis.undetermined.transpose();
  const Eigen::MatrixXd covariance = projector * analysis.covariance * projector;
  for (std::size_t ia = 0; ia < members.size(); ++ia) {
    for (std::size_t ib = ia + 1; ib < members.size(); ++ib) {
      const int a = members[ia], b = members[ib];
      // 2. The direction of span(U) with the least weight off the pair.
      Eigen::MatrixXd off(p - 2, U.cols());
      for (int j = 0, row = 0; j < p; ++j) {
        if (j != a && j != b) off.row(row++) = U.row(j);
      }
      Eigen::VectorXd x = Eigen::VectorXd::Unit(U.cols(), 0);
      if (off.rows() > 0) {
        const Eigen::JacobiSVD<Eigen::MatrixXd> off_svd(off, Eigen::ComputeFullV);
        x = off_svd.matrixV().col(U.cols() - 1);
      }
      const Eigen::VectorXd v = U * x;  // unit
      if (std::abs(v[a]) < threshold || std::abs(v[b]) < threshold) continue;
      if (std::sqrt(std::max(0.0, 1.0 - v[a] * v[a] - v[b] * v[b])) > threshold) continue;
      const double va = v[a], vb = v[b];
      const double pa = std::exp(fit[a]), pb = std::exp(fit[b]);
      const double ratio = -pa * va / (pb * vb);  // c of the sum p_a + c p_b
      const double sum = pa + ratio * pb;
      // 3. Cost change along the product line and the sum curve, theta_a moved by +-step (less
      // on the side where p_a alone would exceed the sum).
      double product_change = 0.0, sum_change = 0.0;
      for (double sign : {-1.0, 1.0}) {
        double step = options.confirmation_step;
        if (ratio > 0.0 && sign > 0.0) step = std::min(step, 0.5 * std::log(sum / pa));
        std::vector<double> trial = fit;
        trial[a] = fit[a] + sign * step;
        trial[b] = fit[b] + sign * step * vb / va;
        const double cp = CostAt(data_problem, theta, trial);
        product_change = std::max(product_change, std::isfinite(cp) ? cp - base_cost : 1e300);
        if (ratio > 0.0) {
          const double new_pb = (sum - std::exp(trial[a])) / ratio;
          trial[b] = std::log(std::max(new_pb, 1e-300));
          const double cs = new_pb > 0.0 ? CostAt(data_problem, theta, trial) : 1e300;
          sum_change = std::max(sum_change, std::isfinite(cs) ? cs - base_cost : 1e300);
        }
      }
      DeterminedCombination combination;
      combination.sum_cost_change =
          ratio > 0.0 ? sum_change : std::numeric_limits<double>::infinity();
      combination.product_cost_change = product_change;
      combination.parameters = {setup.specs[a].name, setup.specs[b].name};
      Eigen::VectorXd gradient = Eigen::VectorXd::Zero(p);  // d combination / d theta
      if (ratio > 0.0 && sum_change <= product_change) {
        combination.form = DeterminedCombination::Form::kSum;
        combination.coefficients = {1.0, ratio};
        combination.value = sum;
        combination.expression = setup.specs[a].name + " + " + FormatNumber(ratio, 4) + "*" +
                                 setup.specs[b].name;
        gradient[a] = pa;
        gradient[b] = ratio * pb;
      } else {
        combination.form = DeterminedCombination::Form::kProduct;
        double ea = vb, eb = -va;  // exponents orthogonal to v, largest 1
        const double largest = std::max(std::abs(ea), std::abs(eb));
        ea /= largest;
        eb /= largest;
        if (ea < 0.0 && eb < 0.0) {
          ea = -ea;
          eb = -eb;
        }
        combination.coefficients = {ea, eb};
        combination.value = std::pow(pa, ea) * std::pow(pb, eb);
        combination.expression = setup.specs[a].name + "^" + FormatNumber(ea, 3) + " * " +
                                 setup.specs[b].name + "^" + FormatNumber(eb, 3);
        gradient[a] = ea * combination.value;
        gradient[b] = eb * combination.value;
      }
      // 4. Constant along every undetermined direction, or not determined at all.
      if ((analysis.undetermined.transpose() * gradient).norm() > threshold * gradient.norm()) {
        continue;
      }
      combination.sd = std::sqrt(std::max(0.0, gradient.dot(covariance * gradient)));
      out.push_back(combination);
    }
  }
  return out;
}

// `point` with the members of every determined sum of `combinations` (formed at another point)
// scaled by a common factor so that the sum has its recorded value again (within the bounds).
std::vector<double> RestoreSums(const FitSetup& setup,
                                const std::vector<DeterminedCombination>& combinations,
                                std::vector<double> point) {
  for (const DeterminedCombination& c : combinations) {
    if (c.form != DeterminedCombination::Form::kSum) continue;
    std::vector<int> index;
    double sum = 0.0;
    for (std::size_t m = 0; m < c.parameters.size(); ++m) {
      for (int j = 0; j < setup.p; ++j) {
        if (setup.specs[j].name == c.parameters[m]) index.push_back(j);
      }
    }
    if (index.size() != c.parameters.size()) continue;
    for (std::size_t m = 0; m < index.size(); ++m) {
      sum += c.coefficients[m] * std::exp(point[index[m]]);
    }
    if (!(sum > 0.0) || !(c.value > 0.0)) continue;
    const double shift = std::log(c.value / sum);
    for (int j : index) point[j] = std::clamp(point[j] + shift, setup.lower[j], setup.upper[j]);
  }
  return point;
}

// Robust sd of white noise from successive differences: median |r_{k+1} - r_k| / (0.6745 sqrt 2).
double SuccessiveDifferenceSd(const std::vector<double>& r) {
  if (r.size() < 3) return 0.0;
  std::vector<double> d;
  for (std::size_t k = 1; k < r.size(); ++k) d.push_back(std::abs(r[k] - r[k - 1]));
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2] / (0.6745 * std::sqrt(2.0));
}

// Complex log-slope d ln H / d ln omega of the model at each omega (central difference in
// ln omega, phase from the ratio so no 2 pi jump): near a lightly damped pole or zero it is
// ~ -+1/d, d the relative distance to the feature. h = 1e-5 is far below the point spacing and
// the relative distance of any point that can see a feature, far above the rounding of ln H.
std::vector<std::complex<double>> LogSlopes(const FrequencyResponseModel& model,
                                            const std::vector<double>& values,
                                            const std::vector<double>& omega) {
  constexpr double kStep = 1e-5;
  std::vector<double> shifted;
  for (double w : omega) {
    shifted.push_back(w * std::exp(kStep));
    shifted.push_back(w * std::exp(-kStep));
  }
  const std::vector<Complex<double>> h = model.Evaluate(values, shifted);
  std::vector<std::complex<double>> out(omega.size());
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const std::complex<double> up(h[2 * k].re, h[2 * k].im), down(h[2 * k + 1].re, h[2 * k + 1].im);
    out[k] = std::log(up / down) / (2.0 * kStep);
    if (!std::isfinite(out[k].real()) || !std::isfinite(out[k].imag())) out[k] = 0.0;
  }
  return out;
}

// |N(0,1)| quantile: z with erfc(z / sqrt 2) = p (bisection; p in (0, 1)).
double TwoSidedNormalQuantile(double p) {
  double low = 0.0, high = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (std::erfc(mid / std::numbers::sqrt2) > p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

ModelAdequacy AssessAdequacy(const std::vector<PointResidual>& points,
                             const std::vector<std::complex<double>>& slopes,
                             const FrequencyFitOptions& options) {
  ModelAdequacy out;
  const std::size_t n = points.size();
  std::vector<double> rm(n), rp(n);
  for (std::size_t k = 0; k < n; ++k) {
    rm[k] = points[k].weight * points[k].magnitude_error_db / (20.0 / std::log(10.0));
    rp[k] = points[k].weight * points[k].phase_error_deg / kRadToDeg;
  }
  double sm, sp;
  if (options.noise_level > 0.0) {
    out.noise_estimated = false;
    sm = sp = options.noise_level;
  } else {
    sm = SuccessiveDifferenceSd(rm);
    sp = SuccessiveDifferenceSd(rp);
    // Multiplicative noise has equal sd in ln|H| and arg H; allow a factor 3 between them but
    // no more, so that a garbage component (e.g. a phase in the wrong unit) cannot declare
    // itself noise.
    const double smallest = std::min(sm, sp);
    sm = std::min(sm, 3.0 * smallest);
    sp = std::min(sp, 3.0 * smallest);
  }
  sm = std::max(sm, options.residual_floor);
  sp = std::max(sp, options.residual_floor);
  out.noise_level_magnitude = sm;
  out.noise_level_phase = sp;
  // With a robust loss the data are declared to hold gross errors, and a point counts at most as
  // a 4-sigma residual (z^2 = 16), as the loss weighs it. Without one the data are declared
  // Gaussian and nothing is clipped: a lightly damped mode narrower than the point spacing is
  // misfitted at the one or two points next to its resonance only, and a clip would let such a
  // misfit pass as an outlier (a missing damper showed a window mean of 77 noise variances,
  // clipped to under 5).
  const double kClip = options.loss == RobustLoss::kNone ? std::numeric_limits<double>::infinity()
                                                         : 16.0;
  std::vector<double> zm(n), zp(n), clipped(n);
  double total = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    zm[k] = (rm[k] / sm) * (rm[k] / sm);
    zp[k] = (rp[k] / sp) * (rp[k] / sp);
    clipped[k] = 0.5 * (std::min(zm[k], kClip) + std::min(zp[k], kClip));
    total += clipped[k];
  }
  out.mean_square = n > 0 ? total / static_cast<double>(n) : 0.0;
  const int window = std::min<int>(options.adequacy_window, static_cast<int>(n));
  std::vector<bool> flagged(n, false);
  for (int start = 0; window > 0 && start + window <= static_cast<int>(n); ++start) {
    double sum = 0.0;
    for (int k = start; k < start + window; ++k) sum += clipped[k];
    const double mean = sum / window;
    if (mean > out.worst_window_mean_square) {
      out.worst_window_mean_square = mean;
      out.worst_window_hz = points[start + window / 2].omega_rad_s / (2.0 * std::numbers::pi);
    }
    if (mean > options.local_adequacy_threshold) {
      for (int k = start; k < start + window; ++k) {
        if (clipped[k] > 1.0) flagged[k] = true;
      }
    }
  }
  out.mean_square_limit = options.adequacy_threshold > 0.0
                              ? options.adequacy_threshold
                              : 1.0 + 8.0 / std::sqrt(std::max<double>(1.0, n));
  const bool globally_bad = out.mean_square > out.mean_square_limit;
  if (globally_bad) {
    // The windows above the global limit form the disagreement bands.
    for (int start = 0; window > 0 && start + window <= static_cast<int>(n); ++start) {
      double sum = 0.0;
      for (int k = start; k < start + window; ++k) sum += clipped[k];
      if (sum / window <= 2.0 * out.mean_square_limit) continue;
      for (int k = start; k < start + window; ++k) {
        if (clipped[k] > 1.0) flagged[k] = true;
      }
    }
  }
  // Per-feature damping score test (see resonance_test_level). Why a score and not a window: a
  // mode narrower than the point spacing whose damping the model gets wrong misfits the one or
  // two points either side only, by a phase ~ zeta / d of OPPOSITE signs (d the relative
  // distance: 0.023 rad at 1.5 % for zeta 3.5e-4, ~5 noise sd at 0.5 %), which the 9-point
  // window mean dilutes below its limit. The derivative of ln H with respect to the damping
  // ratio of a lightly damped pole p = omega_n (-zeta + j) is -omega_n / (j omega - p) =
  // -j (omega_n / omega) d(ln H)/d(ln omega) restricted to that pole, and the same for a zero,
  // so -j times the model's log-slope is the signature of more damping at the feature without
  // knowing which parameter would supply it. T = (g'z)^2 / g'g is the Rao score statistic of a
  // damping perturbation there: chi-square(1) on white noise, smaller after the fit (whatever
  // part of g the fitted parameters can produce is already out of the residual), so the
  // Bonferroni limit over the features is conservative. With a robust loss the normalised
  // residuals are clipped at 4 (as the global test clips z^2 at 16).
  if (options.resonance_test_level > 0.0 && slopes.size() == n && n >= 3) {
    const double clip = options.loss == RobustLoss::kNone ? std::numeric_limits<double>::infinity()
                                                          : 4.0;
    std::vector<std::size_t> features;
    for (std::size_t k = 0; k < n; ++k) {
      const double a = std::abs(slopes[k]);
      if (a < kFeatureMinimumSlope) continue;
      if (k > 0 && std::abs(slopes[k - 1]) > a) continue;
      if (k + 1 < n && std::abs(slopes[k + 1]) >= a) continue;
      features.push_back(k);
    }
    out.num_features = static_cast<int>(features.size());
    if (!features.empty()) {
      const double z = TwoSidedNormalQuantile(options.resonance_test_level /
                                              static_cast<double>(features.size()));
      out.feature_score_limit = z * z;
      const int half = options.adequacy_window / 2;
      for (std::size_t f : features) {
        const std::size_t begin = f >= static_cast<std::size_t>(half) ? f - half : 0;
        const std::size_t end = std::min(n, f + half + 1);
        double score = 0.0, information = 0.0;
        for (std::size_t k = begin; k < end; ++k) {
          // Signature of more damping at the feature: -j times the log-slope.
          const double gm = points[k].weight * slopes[k].imag() / sm;
          const double gp = -points[k].weight * slopes[k].real() / sp;
          const double em = std::clamp(rm[k] / sm, -clip, clip);
          const double ep = std::clamp(rp[k] / sp, -clip, clip);
          score += gm * em + gp * ep;
          information += gm * gm + gp * gp;
        }
        const double t = information > 0.0 ? score * score / information : 0.0;
        if (t > out.worst_feature_score) {
          out.worst_feature_score = t;
          out.worst_feature_hz = points[f].omega_rad_s / (2.0 * std::numbers::pi);
        }
        if (t > out.feature_score_limit) {
          for (std::size_t k = begin; k < end; ++k) flagged[k] = true;
        }
      }
    }
  }
  const bool feature_bad = out.num_features > 0 && out.worst_feature_score > out.feature_score_limit;
  out.adequate = !globally_bad && !feature_bad &&
                 out.worst_window_mean_square <= options.local_adequacy_threshold;
  // Bands: runs of flagged points, bridging gaps of up to 2 points.
  std::size_t k = 0;
  while (k < n) {
    if (!flagged[k]) {
      ++k;
      continue;
    }
    std::size_t end = k;
    std::size_t scan = k;
    while (scan < n && scan <= end + 5) {
      if (flagged[scan]) end = scan;
      ++scan;
    }
    DisagreementBand band;
    band.low_hz = points[k].omega_rad_s / (2.0 * std::numbers::pi);
    band.high_hz = points[end].omega_rad_s / (2.0 * std::numbers::pi);
    double db = 0.0, deg = 0.0, msm = 0.0, msp = 0.0;
    for (std::size_t j = k; j <= end; ++j) {
      db += points[j].magnitude_error_db * points[j].magnitude_error_db;
      deg += points[j].phase_error_deg * points[j].phase_error_deg;
      msm += zm[j];
      msp += zp[j];
    }
    const double count = static_cast<double>(end - k + 1);
    band.rms_magnitude_error_db = std::sqrt(db / count);
    band.rms_phase_error_deg = std::sqrt(deg / count);
    band.mean_square_magnitude = msm / count;
    band.mean_square_phase = msp / count;
    band.description =
        FormatNumber(band.low_hz, 3) + "-" + FormatNumber(band.high_hz, 3) + " Hz (" +
        FormatNumber(2.0 * std::numbers::pi * band.low_hz, 3) + "-" +
        FormatNumber(2.0 * std::numbers::pi * band.high_hz, 3) + " rad/s): " +
        (band.mean_square_magnitude >= band.mean_square_phase ? "mainly magnitude"
                                                              : "mainly phase") +
        ", " + FormatNumber(band.rms_magnitude_error_db, 3) + " dB and " +
        FormatNumber(band.rms_phase_error_deg, 3) + " deg RMS (noise " +
        FormatNumber(sm * 20.0 / std::log(10.0), 2) + " dB, " + FormatNumber(sp * kRadToDeg, 2) +
        " deg)";
    out.bands.push_back(band);
    k = end + 1;
  }
  std::ostringstream text;
  text << (out.adequate ? "the model explains the data" : "the model does NOT explain the data")
       << ": residual mean square " << FormatNumber(out.mean_square, 3) << " x the noise (limit "
       << FormatNumber(out.mean_square_limit, 3) << "), worst window "
       << FormatNumber(out.worst_window_mean_square, 3) << " at "
       << FormatNumber(out.worst_window_hz, 3) << " Hz (limit "
       << FormatNumber(options.local_adequacy_threshold, 3) << ")";
  if (out.num_features > 0) {
    text << ", damping score at the narrow features " << FormatNumber(out.worst_feature_score, 3)
         << " at " << FormatNumber(out.worst_feature_hz, 4) << " Hz (limit "
         << FormatNumber(out.feature_score_limit, 3) << ", " << out.num_features
         << (out.num_features == 1 ? " feature)" : " features)");
  }
  text << "; noise "
       << (out.noise_estimated ? "estimated from the residuals' successive differences"
                               : "given (noise_level)")
       << ": " << FormatNumber(sm * 20.0 / std::log(10.0), 3) << " dB, "
       << FormatNumber(sp * kRadToDeg, 3) << " deg";
  out.description = text.str();
  return out;
}

}  // namespace

namespace {
FrequencyFitResult FitOnce(const FrequencyResponseModel& model, const FrequencyData& data,
                           const std::vector<FitParameter>& parameters,
                           const FrequencyFitOptions& options);

// Median of |values| (values copied).
double MedianAbsolute(std::vector<double> values) {
  for (double& v : values) v = std::abs(v);
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}
}  // namespace

FrequencyFitResult FitFrequencyResponse(const FrequencyResponseModel& model,
                                        const FrequencyData& data,
                                        const std::vector<FitParameter>& parameters,
                                        const FrequencyFitOptions& options) {
  FrequencyFitResult robust = FitOnce(model, data, parameters, options);
  if (options.loss == RobustLoss::kNone || options.outlier_threshold == 0.0 ||
      robust.status == FitStatus::kFailure || robust.points.size() != data.size()) {
    return robust;
  }
  // Outliers at the robust fit: robust z of each component (MAD about zero) above the threshold.
  const std::size_t n = robust.points.size();
  std::vector<double> rm(n), rp(n);
  for (std::size_t k = 0; k < n; ++k) {
    rm[k] = robust.points[k].weight * robust.points[k].magnitude_error_db * std::log(10.0) / 20.0;
    rp[k] = robust.points[k].weight * robust.points[k].phase_error_deg / kRadToDeg;
  }
  const double sm = std::max(1.4826 * MedianAbsolute(rm), options.residual_floor);
  const double sp = std::max(1.4826 * MedianAbsolute(rp), options.residual_floor);
  std::vector<bool> outlier(n, false);
  std::size_t num_outliers = 0;
  for (std::size_t k = 0; k < n; ++k) {
    outlier[k] = std::abs(rm[k]) > options.outlier_threshold * sm ||
                 std::abs(rp[k]) > options.outlier_threshold * sp;
    if (outlier[k]) ++num_outliers;
  }
  // Nothing to reject, or so much that the rest cannot carry the fit: the robust fit stands.
  if (num_outliers == 0 || 2 * (n - num_outliers) <= parameters.size() + 2 ||
      num_outliers * 4 > n) {
    return robust;
  }
  std::vector<double> omega, weights;
  std::vector<std::complex<double>> response;
  for (std::size_t k = 0; k < n; ++k) {
    if (outlier[k]) continue;
    omega.push_back(data.omega_rad_s[k]);
    response.push_back(data.response[k]);
    weights.push_back(data.weights[k]);
  }
  FrequencyData clean = MakeFrequencyData(omega, response, weights, data.source_file);
  clean.source_file = data.source_file;
  FrequencyFitOptions plain = options;
  plain.loss = RobustLoss::kNone;
  FrequencyFitResult result = FitOnce(model, clean, parameters, plain);
  for (std::size_t k = 0; k < n; ++k) {
    if (outlier[k]) result.outliers.push_back(robust.points[k]);
  }
  std::string where;
  for (const PointResidual& r : result.outliers) {
    where += (where.empty() ? "" : ", ") + FormatNumber(r.omega_rad_s / (2.0 * std::numbers::pi), 4);
  }
  result.summary.message += (result.summary.message.empty() ? "" : "; ") +
                            std::to_string(result.outliers.size()) +
                            " outlier(s) rejected at " + where +
                            " Hz (robust fit first), then fitted without the loss on the other " +
                            std::to_string(clean.size()) + " points";
  result.summary.total_time_s += robust.summary.total_time_s;
  return result;
}

namespace {
FrequencyFitResult FitOnce(const FrequencyResponseModel& model, const FrequencyData& data,
                           const std::vector<FitParameter>& parameters,
                           const FrequencyFitOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw InputError("", "fit options", "", error);
  ProgressTracker progress(options, start_time);
  FitSetup setup;
  setup.progress = &progress;
  setup.model = &model;
  setup.data = &data;
  setup.options = &options;
  setup.specs = OrderParameters(model.ParameterNames(), parameters);
  const int p = static_cast<int>(setup.specs.size());
  setup.p = p;
  const int n_residuals = 2 * static_cast<int>(data.size());
  setup.data_residuals = n_residuals;
  if (p == 0) throw InputError("", "parameters", "", "at least one parameter to fit");
  if (n_residuals <= p) {
    throw InputError(
        data.source_file, "data points", std::to_string(data.size()),
        "more residuals (2 per point) than the " + std::to_string(p) + " fitted parameters");
  }
  for (const auto& s : setup.specs) {
    setup.scales.push_back(s.scale);
    setup.lower.push_back(LowerTheta(s));
    setup.upper.push_back(UpperTheta(s));
    setup.theta0.push_back(ToTheta(s.initial, s.scale));
  }

  std::vector<double> theta = setup.theta0;
  const Eigen::MatrixXd no_prior(0, p);
  const Eigen::MatrixXd weak_prior =
      options.prior_weight > 0.0
          ? Eigen::MatrixXd(options.prior_weight * Eigen::MatrixXd::Identity(p, p))
          : no_prior;
  std::unique_ptr<ceres::Problem> problem =
      MakeProblem(setup, theta.data(), weak_prior, true, options.loss);
  std::unique_ptr<ceres::Problem> data_problem =
      MakeProblem(setup, theta.data(), no_prior, false, options.loss);

  // ---- Starts, each with the global stage ----
  std::mt19937_64 generator(options.seed);
  FrequencyFitResult result;
  FrequencyFitSummary& summary = result.summary;
  summary.num_starts = options.num_starts;
  StageResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int start = 0; start < options.num_starts; ++start) {
    std::vector<double> from = setup.theta0;
    if (start > 0) {
      for (int i = 0; i < p; ++i) {
        const double spread = setup.scales[i] == ParameterScale::kLog
                                  ? std::abs(std::log(options.start_spread))
                                  : options.start_spread;
        const double lo = std::max(setup.lower[i], setup.theta0[i] - spread);
        const double hi = std::min(setup.upper[i], setup.theta0[i] + spread);
        from[i] = std::uniform_real_distribution<double>(lo, hi)(generator);
      }
    }
    setup.progress_start = start;
    progress.Enter(FitProgress::Stage::kSearch, start, 0, std::numeric_limits<double>::quiet_NaN());
    StageResult stage = SearchFrom(setup, *problem, theta, from, &result.num_cost_evaluations);
    if (stage.usable) progress.FinishStart(stage.summary.final_cost);
    result.num_scan_rounds += stage.rounds;
    if (stage.converged) ++summary.num_converged_starts;
    if (!stage.usable) continue;
    const bool better = (stage.converged && !best.converged) ||
                        (stage.converged == best.converged && stage.summary.final_cost < best_cost);
    if (better) {
      best_cost = stage.summary.final_cost;
      best = stage;
      summary.best_start = start;
    }
  }
  for (int i = 0; i < p; ++i) {
    FittedParameter fp;
    fp.name = setup.specs[i].name;
    fp.scale = setup.specs[i].scale;
    fp.initial = setup.specs[i].initial;
    fp.lower = setup.specs[i].lower;
    fp.upper = setup.specs[i].upper;
    result.parameters.push_back(fp);
  }
  result.band_description = BandDescription(data);
  result.num_residuals = n_residuals;
  const auto finish = [&] {
    summary.total_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  };
  if (!best.usable) {
    summary.termination = FitTermination::kFailure;
    summary.message = "no start gave a usable solution (model non-finite or Ceres failure)";
    result.status = FitStatus::kFailure;
    finish();
    return result;
  }
  std::vector<double> fit = best.theta;
  ceres::Solver::Summary final_ceres = best.summary;

  const auto at_bounds = [&](const std::vector<double>& t) {
    std::vector<bool> out(p);
    for (int i = 0; i < p; ++i) out[i] = NearBound(t[i], setup.lower[i], setup.upper[i]);
    return out;
  };
  const auto residual_sd = [&](const Linearisation& lin) {
    double ssr = 0.0;
    for (double r : lin.residuals) ssr += r * r;
    const double variance = ssr / static_cast<double>(n_residuals - p);
    return std::max(std::sqrt(variance), options.residual_floor);
  };

  // ---- Identifiability at the search result; null-space prior polish ----
  progress.Enter(FitProgress::Stage::kIdentifiability, summary.best_start, 0, best_cost);
  theta = fit;
  Linearisation lin = Linearise(*data_problem);
  std::vector<bool> bound = at_bounds(fit);
  DirectionAnalysis analysis = AnalyseDirections(setup, lin.jacobian, residual_sd(lin), bound,
                                                 result.band_description, *data_problem, theta,
                                                 fit);
  if (options.prior_weight > 0.0) {
    // Always re-polish without the search's full-rank prior: with no undetermined direction
    // the data alone decide (an empty prior).
    const Eigen::MatrixXd prior =
        analysis.undetermined.cols() > 0
            ? Eigen::MatrixXd(options.prior_weight * analysis.undetermined.transpose())
            : Eigen::MatrixXd(0, p);
    theta = fit;
    std::unique_ptr<ceres::Problem> prior_problem =
        MakeProblem(setup, theta.data(), prior, true, options.loss);
    ceres::Solver::Summary prior_summary;
    progress.Enter(FitProgress::Stage::kPriorPolish, summary.best_start, 0, best_cost);
    ceres::Solver::Options prior_options = SolverOptions(options);
    prior_options.max_num_iterations = options.final_polish_max_iterations;
    progress.AddTo(&prior_options);
    // First from the fit with the undetermined directions moved to the prior mean,
    // theta + U U'(theta_0 - theta): the null set of a determined sum is curved in theta (J_m
    // near its bound with M_L carrying the sum, say), and a polish from the fit would creep
    // along it under the weak prior for hundreds of iterations; from the projected point the
    // determined combinations need only a few steps to return. Kept when it ends at least as low
    // (data + prior) as the fit itself; otherwise the polish runs from the fit.
    bool polished = false;
    if (analysis.undetermined.cols() > 0) {
      const double fit_objective = CostAt(*prior_problem, theta, fit);
      Eigen::VectorXd delta(p);
      for (int i = 0; i < p; ++i) delta[i] = setup.theta0[i] - fit[i];
      const Eigen::VectorXd move =
          analysis.undetermined * (analysis.undetermined.transpose() * delta);
      std::vector<double> projected = fit;
      for (int i = 0; i < p; ++i) {
        projected[i] = std::clamp(fit[i] + move[i], setup.lower[i], setup.upper[i]);
      }
      // The straight move keeps every determined product (its gradient is orthogonal to U) but
      // not a determined sum, whose null set is a curve: its members are scaled back together
      // to the fitted sum (the split the move gave is kept). Without this the polish started
      // off the sum by tens of its sd and wandered (M_L to 0.2 with J_m carrying the whole
      // inertia, on the two-mass drive's 0.1-20 Hz data).
      projected = RestoreSums(setup, FindCombinations(setup, analysis, *data_problem, theta, fit),
                              projected);
      theta = projected;
      ceres::Solve(prior_options, prior_problem.get(), &prior_summary);
      progress.RethrowIfFailed();
      polished = prior_summary.IsSolutionUsable() && std::isfinite(prior_summary.final_cost) &&
                 prior_summary.final_cost <= fit_objective;
    }
    if (!polished) {
      theta = fit;
      ceres::Solve(prior_options, prior_problem.get(), &prior_summary);
      progress.RethrowIfFailed();
    }
    if (prior_summary.IsSolutionUsable() && std::isfinite(prior_summary.final_cost)) {
      fit = theta;
      final_ceres = prior_summary;
      // The reported point is this polish's: it converged or not, whatever the search's last
      // polish did (a search polish that ran out of iterations along a flat direction the
      // prior now holds still ends converged here).
      best.converged = prior_summary.termination_type == ceres::CONVERGENCE;
      theta = fit;
      lin = Linearise(*data_problem);
      bound = at_bounds(fit);
      analysis = AnalyseDirections(setup, lin.jacobian, residual_sd(lin), bound,
                                   result.band_description, *data_problem, theta, fit);
    }
  }
  summary.termination =
      best.converged ? FitTermination::kConverged : FitTermination::kNoConvergence;
  summary.message = final_ceres.message;
  summary.num_iterations = static_cast<int>(final_ceres.iterations.size());
  summary.initial_cost = best.summary.initial_cost;
  summary.final_cost = final_ceres.final_cost;
  summary.ceres_brief_report = final_ceres.BriefReport();
  summary.ceres_full_report = final_ceres.FullReport();

  std::vector<double> values(p);
  for (int i = 0; i < p; ++i) {
    values[i] = FromTheta(fit[i], setup.scales[i]);
    result.parameters[i].value = values[i];
    result.parameters[i].at_bound = bound[i];
    if (bound[i]) result.at_bound_parameters.push_back(setup.specs[i].name);
  }
  double ssr = 0.0;
  for (double r : lin.residuals) ssr += r * r;
  result.residual_variance = ssr / static_cast<double>(n_residuals - p);
  result.directions = analysis.directions;
  result.combinations = FindCombinations(setup, analysis, *data_problem, theta, fit);
  summary.covariance_computed = true;
  summary.covariance_message = "dense SVD pseudo-inverse of the data Jacobian, scaled by s^2 = " +
                               FormatNumber(std::pow(residual_sd(lin), 2)) +
                               (residual_sd(lin) > std::sqrt(result.residual_variance)
                                    ? " (the residual floor)"
                                    : "");
  result.correlation.assign(p, std::vector<double>(p, std::nan("")));
  const double s_final = residual_sd(lin);
  const double fit_cost = CostAt(*data_problem, theta, fit);
  const double spacing = MedianLogSpacing(data);
  const double profile_step = options.profile_step > 0.0 ? options.profile_step : 0.1 * spacing;
  // Cost level of the profile set: profile_level^2 / 2 residual variances (Ceres cost units).
  const double level = 0.5 * options.profile_level * options.profile_level * s_final * s_final;
  // A parameter is itself a combination (a unit direction): when its sd (local, or from the
  // profile with the others re-fitted) exceeds maximum_determined_sd, the data do not determine
  // it, whatever the directions said; profile_theta_sd keeps the width found.
  const auto MarkWideAsUndetermined = [&](FittedParameter& fp) {
    if (fp.theta_sd <= options.maximum_determined_sd) return;
    fp.identifiable = false;
    fp.theta_sd = fp.sd = std::numeric_limits<double>::infinity();
  };
  for (int i = 0; i < p; ++i) {
    FittedParameter& fp = result.parameters[i];
    fp.identifiable = analysis.identifiable[i] && !bound[i];
    if (!fp.identifiable) continue;
    fp.local_theta_sd = std::sqrt(std::max(0.0, analysis.covariance(i, i)));
    // Non-local check: a fine 1-D profile along theta_i (others fixed) over a factor
    // global_scan_factor either side. Walking out from the fit, the valley is the run of grid
    // points within `level` of the fit's cost, bridging runs of up to kSpike points above it
    // (a mode crossing a measured point is a spike much narrower than the valley). A point
    // within the level outside that run, more than two point spacings away (the mode moved past
    // another measured point), is another valley the data cannot tell from this one.
    const bool log_scale = setup.scales[i] == ParameterScale::kLog;
    const double half = log_scale ? std::log(options.global_scan_factor)
                                  : (options.global_scan_factor - 1.0) *
                                        std::max(std::abs(fit[i]), 1e-12);
    const double step = log_scale
                            ? std::max(profile_step, half / options.global_scan_max_points)
                            : half / std::min(200, options.global_scan_max_points);
    const double separation = log_scale ? 2.0 * spacing : 2.0 * spacing * std::abs(fit[i]);
    constexpr int kSpike = 2;
    std::vector<double> trial = fit;
    double width = 0.0;
    double alternative_cost = std::numeric_limits<double>::infinity();
    double alternative = std::numeric_limits<double>::quiet_NaN();
    std::vector<std::pair<double, double>> samples[2];  // per side: (offset, cost)
    for (const double sign : {-1.0, 1.0}) {
      int gap = 0;
      bool in_valley = true;
      for (int k = 1; k * step <= half; ++k) {
        trial[i] = fit[i] + sign * k * step;
        if (trial[i] < setup.lower[i] || trial[i] > setup.upper[i]) break;
        const double c = CostAt(*data_problem, theta, trial);
        ++result.num_cost_evaluations;
        samples[sign > 0.0].emplace_back(k * step, c);
        const bool inside = c - fit_cost <= level;
        if (in_valley) {
          if (inside) {
            gap = 0;
            width = std::max(width, k * step);
          } else if (++gap > kSpike) {
            in_valley = false;
          }
        } else if (inside) {
          if (k * step <= separation) {
            width = std::max(width, k * step);  // the same valley, past a spike
          } else if (c < alternative_cost) {
            alternative_cost = c;
            alternative = trial[i];
          }
        }
      }
      // The valley reaches the end of the scan (a weakly determined parameter, e.g. the damping
      // of a mode narrower than the point spacing): follow it further in growing steps.
      for (double offset = 1.5 * half; in_valley && gap == 0 && width >= half - step &&
                                       offset <= 16.0 * half;
           offset *= 1.5) {
        trial[i] = fit[i] + sign * offset;
        if (trial[i] < setup.lower[i] || trial[i] > setup.upper[i]) break;
        const double c = CostAt(*data_problem, theta, trial);
        ++result.num_cost_evaluations;
        if (!(c - fit_cost <= level)) break;
        width = std::max(width, offset);
      }
    }
    trial[i] = fit[i];
    // Profile likelihood with the others re-fitted. The 1-D profile above holds the others at
    // the fit, and the covariance is local; near a lightly damped mode both can be far narrower
    // than the set the data allow once the others adapt (a stiffness moves its mode, the gain
    // and the other stiffness follow). Re-fits with theta_i pinned (others warm-started, at
    // most kProfileRefitIterations: a re-fit stopped early still bounds the profile from above,
    // so a probe it finds inside the level is inside) at
    //   - just past the edge of the reported interval (1.25 profile_level sd) on each side,
    //     growing by 1.5 while inside, then one probe between the last inside and the first
    //     outside (a weakly determined parameter, e.g. a damping that may be zero); when the
    //     first probe is already outside, the secant of the profile to it gives the sd;
    //   - the lowest local minimum of the 1-D profile past the valley and within `separation`
    //     on each side, within kCandidateLevels levels (the mode on the other side of a measured
    //     point, which re-fitting the others can bring within the level): it widens the valley.
    //     Other valleys further away are found by the 1-D profile only (their alternative value
    //     is checked with the others at the fit).
    if (!std::isfinite(alternative_cost)) {
      constexpr double kCandidateLevels = 10.0;
      std::vector<double> probe = fit;
      std::unique_ptr<ceres::Problem> pinned =
          MakeProblem(setup, probe.data(), no_prior, true, options.loss);
      if (p > 1) pinned->SetManifold(probe.data(), new ceres::SubsetManifold(p, {i}));
      ceres::Solver::Options refit_options = SolverOptions(options);
      refit_options.max_num_iterations = kProfileRefitIterations;
      // Re-fitted cost with theta_i = fit_i + offset, from `from` (others); +inf outside bounds.
      // When that lands above the level, once more with the parameters the data do not
      // determine (or that sit at a bound) back at their start values: a local re-fit cannot
      // travel far along their flat directions, and the fit may sit at a corner of them (a belt
      // softened until its mode fits the noise) where a partner of theta_i looks determined.
      std::vector<double> reset_from = fit;
      bool any_reset = false;
      for (int j = 0; j < p; ++j) {
        if (j == i || (analysis.identifiable[j] && !bound[j])) continue;
        const double margin = 1e-3 * (setup.upper[j] - setup.lower[j]);
        reset_from[j] = std::isfinite(margin) && margin > 0.0
                            ? std::clamp(setup.theta0[j], setup.lower[j] + margin,
                                         setup.upper[j] - margin)
                            : setup.theta0[j];
        any_reset = any_reset || reset_from[j] != fit[j];
      }
      const auto refit_once = [&](double offset, const std::vector<double>& from,
                                  std::vector<double>* result_theta) {
        probe = from;
        probe[i] = fit[i] + offset;
        if (probe[i] <= setup.lower[i] || probe[i] >= setup.upper[i]) {
          return std::numeric_limits<double>::infinity();
        }
        ceres::Solver::Summary pinned_summary;
        ceres::Solve(refit_options, pinned.get(), &pinned_summary);
        ++result.num_profile_refits;
        if (!pinned_summary.IsSolutionUsable()) return std::numeric_limits<double>::infinity();
        *result_theta = probe;
        const double c = CostAt(*data_problem, theta, probe);
        return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
      };
      const auto refit = [&](double offset, const std::vector<double>& from,
                             std::vector<double>* result_theta) {
        const double c = refit_once(offset, from, result_theta);
        if (c - fit_cost <= level || !any_reset) return c;
        std::vector<double> other;
        const double c_reset = refit_once(offset, reset_from, &other);
        if (c_reset < c) *result_theta = other;
        return std::min(c, c_reset);
      };
      // The first probe, in reported interval half-widths: an interval whose edge is too narrow
      // by more than this is widened (the probe lands inside the level).
      constexpr double kFirstProbe = 1.25;
      double refit_width = width;
      for (const double sign : {-1.0, 1.0}) {
        std::vector<double> others = fit, found;
        double offset = std::max(kFirstProbe * options.profile_level *
                                     std::max(fp.local_theta_sd, fp.profile_theta_sd),
                                 step);
        double last_inside = 0.0;
        double rise = std::numeric_limits<double>::infinity();  // at the first probe outside
        while (offset <= 16.0 * half) {
          rise = refit(sign * offset, others, &found) - fit_cost;
          if (!(rise <= level)) break;
          last_inside = offset;
          others = found;
          offset *= 1.5;
        }
        if (last_inside > 0.0 && offset <= 16.0 * half) {
          const double middle = std::sqrt(last_inside * offset);
          if (refit(sign * middle, others, &found) - fit_cost <= level) last_inside = middle;
        } else if (last_inside == 0.0 && std::isfinite(rise) && rise > 0.0) {
          // The first probe is outside: the secant of the re-fitted profile from the fit to it,
          // offset * s / sqrt(2 rise), is the profile's sd where it is quadratic (the probe just
          // outside the level, the edge between the reported one and the probe).
          last_inside = options.profile_level * offset * s_final / std::sqrt(2.0 * rise);
          last_inside = std::min(last_inside, offset);
        }
        refit_width = std::max(refit_width, last_inside);
        // The lowest 1-D local minimum past the valley.
        const auto& side = samples[sign > 0.0];
        double candidate = 0.0, candidate_cost = fit_cost + kCandidateLevels * level;
        for (std::size_t k = 1; k + 1 < side.size(); ++k) {
          if (side[k].first <= std::max(width, last_inside) + step) continue;
          if (side[k].first > separation) break;
          if (side[k].second < side[k - 1].second && side[k].second <= side[k + 1].second &&
              side[k].second < candidate_cost) {
            candidate = side[k].first;
            candidate_cost = side[k].second;
          }
        }
        if (candidate > 0.0) {
          const double c = refit(sign * candidate, fit, &found);
          if (c - fit_cost <= level) refit_width = std::max(refit_width, candidate);
        }
      }
      width = std::max(width, refit_width);
    }
    fp.profile_theta_sd = width / options.profile_level;
    if (std::isfinite(alternative_cost)) {
      fp.identifiable = false;
      fp.alternative_value = FromTheta(alternative, setup.scales[i]);
      continue;
    }
    fp.theta_sd = std::max(fp.local_theta_sd, fp.profile_theta_sd);
    fp.sd = fp.scale == ParameterScale::kLog ? fp.value * fp.theta_sd : fp.theta_sd;
    MarkWideAsUndetermined(fp);
  }
  // Partners of a parameter at a bound: with it pinned, its share of a determined sum (or
  // product) is carried by the others, which then look determined although the data cannot
  // exclude the interior. Re-fit with the bound parameter pinned at its start value and beyond
  // (inside the bounds): while that costs less than the profile level, every parameter the
  // re-fit moved gets an sd of at least |move| / profile_level (the point lies inside their
  // profile set, the others re-fitted: a profile likelihood along the pinned parameter).
  for (int j = 0; j < p; ++j) {
    // Also a parameter left locally undetermined on a plateau (a friction whose effect vanishes
    // against its partner's, just off its bound): its partners look determined the same way.
    const bool plateau = !bound[j] && !analysis.identifiable[j];
    if (!(bound[j] || plateau) || NearBound(setup.theta0[j], setup.lower[j], setup.upper[j])) {
      continue;
    }
    if (std::abs(setup.theta0[j] - fit[j]) < 1e-3) continue;
    // Probes: the start value, then further from the fit in steps of ln(2) / 4 (log scale) or a
    // quarter of the start's distance (linear), while the re-fit stays within the level (at
    // most a factor 8 beyond the start).
    const double away = setup.theta0[j] > fit[j] ? 1.0 : -1.0;
    const double increment = setup.scales[j] == ParameterScale::kLog
                                 ? 0.25 * std::log(2.0)
                                 : 0.25 * std::abs(setup.theta0[j] - fit[j]);
    std::vector<double> probe = fit;
    for (int k = 0; k < 12; ++k) {
      const double target = setup.theta0[j] + away * k * increment;
      if (target <= setup.lower[j] || target >= setup.upper[j]) break;
      probe[j] = target;
      std::unique_ptr<ceres::Problem> pinned =
          MakeProblem(setup, probe.data(), no_prior, true, options.loss);
      pinned->SetManifold(probe.data(), new ceres::SubsetManifold(p, {j}));
      ceres::Solver::Summary pinned_summary;
      ceres::Solve(SolverOptions(options), pinned.get(), &pinned_summary);
      if (!pinned_summary.IsSolutionUsable()) break;
      const double c = CostAt(*data_problem, theta, probe);
      if (!(c - fit_cost <= level)) break;
      for (int i = 0; i < p; ++i) {
        FittedParameter& fp = result.parameters[i];
        if (i == j || !fp.identifiable) continue;
        const double move = std::abs(probe[i] - fit[i]) / options.profile_level;
        if (move <= fp.theta_sd) continue;
        fp.profile_theta_sd = std::max(fp.profile_theta_sd, move);
        fp.theta_sd = move;
        fp.sd = fp.scale == ParameterScale::kLog ? fp.value * fp.theta_sd : fp.theta_sd;
        MarkWideAsUndetermined(fp);
      }
    }
  }
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      if (!result.parameters[i].identifiable || !result.parameters[j].identifiable) continue;
      const double denominator =
          std::sqrt(analysis.covariance(i, i) * analysis.covariance(j, j));
      result.correlation[i][j] = denominator > 0.0 ? analysis.covariance(i, j) / denominator : 0.0;
    }
  }

  // ---- Fit quality and verdicts ----
  result.points = CompareFrequencyResponse(model, data, values);
  const ResidualStatistics quality = SummarizeResiduals(result.points);
  result.rms_magnitude_error_db = quality.rms_magnitude_error_db;
  result.rms_phase_error_deg = quality.rms_phase_error_deg;
  result.max_abs_magnitude_error_db = quality.max_abs_magnitude_error_db;
  result.max_abs_phase_error_deg = quality.max_abs_phase_error_deg;
  result.adequacy = AssessAdequacy(result.points, LogSlopes(model, values, data.omega_rad_s), options);
  if (!result.converged()) {
    result.status = FitStatus::kNoConvergence;
  } else if (!result.adequacy.adequate) {
    result.status = FitStatus::kFitInadequate;
  } else if (!result.at_bound_parameters.empty()) {
    result.status = FitStatus::kAtBound;
  } else {
    result.status = FitStatus::kOk;
  }
  finish();
  return result;
}
}  // namespace

ResidualStatistics SummarizeResiduals(const std::vector<PointResidual>& points) {
  ResidualStatistics out;
  if (points.empty()) return out;
  double sum_db = 0.0, sum_deg = 0.0;
  for (const auto& point : points) {
    sum_db += point.magnitude_error_db * point.magnitude_error_db;
    sum_deg += point.phase_error_deg * point.phase_error_deg;
    out.max_abs_magnitude_error_db =
        std::max(out.max_abs_magnitude_error_db, std::abs(point.magnitude_error_db));
    out.max_abs_phase_error_deg =
        std::max(out.max_abs_phase_error_deg, std::abs(point.phase_error_deg));
  }
  const double n = static_cast<double>(points.size());
  out.rms_magnitude_error_db = std::sqrt(sum_db / n);
  out.rms_phase_error_deg = std::sqrt(sum_deg / n);
  return out;
}

}  // namespace frlq
