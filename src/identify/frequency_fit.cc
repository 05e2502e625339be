#include "identify/frequency_fit.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/normal_prior.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>

#include "core/input_error.h"

namespace frlq {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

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
         FormatNumber(data.omega_rad_s.back() * to_hz, 3) + " Hz";
}

}  // namespace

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
  if (!(identifiability_component_threshold > 0.0 && identifiability_component_threshold < 1.0)) {
    return fail("identifiability_component_threshold", identifiability_component_threshold,
                "in (0, 1)");
  }
  return true;
}

std::string FrequencyFitSummary::BriefReport() const {
  std::ostringstream out;
  out << "Frequency fit: " << ToString(termination) << " (best of " << num_starts << " starts: #"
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

FrequencyFitResult FitFrequencyResponse(const FrequencyResponseModel& model,
                                        const FrequencyData& data,
                                        const std::vector<FitParameter>& parameters,
                                        const FrequencyFitOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw InputError("", "fit options", "", error);
  const std::vector<std::string> names = model.ParameterNames();
  const std::vector<FitParameter> specs = OrderParameters(names, parameters);
  const int p = static_cast<int>(specs.size());
  const int n_residuals = 2 * static_cast<int>(data.size());
  if (p == 0) throw InputError("", "parameters", "", "at least one parameter to fit");
  if (n_residuals <= p) {
    throw InputError(
        data.source_file, "data points", std::to_string(data.size()),
        "more residuals (2 per point) than the " + std::to_string(p) + " fitted parameters");
  }
  std::vector<ParameterScale> scales;
  for (const auto& s : specs) scales.push_back(s.scale);

  // ---- Problem: theta (one block of p values), residual blocks over the data points ----
  std::vector<double> theta(p);
  for (int i = 0; i < p; ++i) theta[i] = ToTheta(specs[i].initial, specs[i].scale);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // The data residuals only, sharing theta: for the Jacobian and covariance (without prior).
  ceres::Problem data_problem(problem_options);
  std::vector<ceres::ResidualBlockId> data_blocks;
  const auto add_group = [&](std::size_t first, std::size_t count) {
    std::vector<double> omega(data.omega_rad_s.begin() + first,
                              data.omega_rad_s.begin() + first + count);
    std::vector<std::complex<double>> inverse;
    for (std::size_t k = first; k < first + count; ++k) inverse.push_back(1.0 / data.response[k]);
    std::vector<double> weights(data.weights.begin() + first, data.weights.begin() + first + count);
    auto* functor = new PointGroupCost(&model, scales, std::move(omega), std::move(inverse),
                                       std::move(weights), options);
    auto* copy = new PointGroupCost(*functor);
    for (auto [target, f] : {std::pair{&problem, functor}, std::pair{&data_problem, copy}}) {
      auto* cost = new ceres::DynamicAutoDiffCostFunction<PointGroupCost, kFitJetStride>(f);
      cost->AddParameterBlock(p);
      cost->SetNumResiduals(f->num_residuals());
      ceres::LossFunction* loss = nullptr;
      if (options.loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(options.loss_scale);
      if (options.loss == RobustLoss::kCauchy) loss = new ceres::CauchyLoss(options.loss_scale);
      target->AddResidualBlock(cost, loss, theta.data());
    }
  };
  if (options.loss == RobustLoss::kNone) {
    add_group(0, data.size());
  } else {
    for (std::size_t k = 0; k < data.size(); ++k) add_group(k, 1);
  }
  if (options.prior_weight > 0.0) {
    // theta_i - theta_i,initial, scaled: a zero-mean Gaussian prior of sd 1/prior_weight.
    Eigen::VectorXd prior_mean(p);
    for (int i = 0; i < p; ++i) prior_mean[i] = ToTheta(specs[i].initial, specs[i].scale);
    const Eigen::MatrixXd prior_scale = options.prior_weight * Eigen::MatrixXd::Identity(p, p);
    problem.AddResidualBlock(new ceres::NormalPrior(prior_scale, prior_mean), nullptr,
                             theta.data());
  }
  std::vector<double> lower(p), upper(p);
  for (int i = 0; i < p; ++i) {
    lower[i] = LowerTheta(specs[i]);
    upper[i] = UpperTheta(specs[i]);
    if (std::isfinite(lower[i])) problem.SetParameterLowerBound(theta.data(), i, lower[i]);
    if (std::isfinite(upper[i])) problem.SetParameterUpperBound(theta.data(), i, upper[i]);
  }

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

  // ---- Multi-start ----
  std::mt19937_64 generator(options.seed);
  FrequencyFitResult result;
  FrequencyFitSummary& summary = result.summary;
  summary.num_starts = options.num_starts;
  std::vector<double> best_theta;
  double best_cost = std::numeric_limits<double>::infinity();
  bool best_converged = false;
  ceres::Solver::Summary best_ceres;
  for (int start = 0; start < options.num_starts; ++start) {
    for (int i = 0; i < p; ++i) {
      if (start == 0) {
        theta[i] = ToTheta(specs[i].initial, specs[i].scale);
        continue;
      }
      const double center = ToTheta(specs[i].initial, specs[i].scale);
      const double spread = specs[i].scale == ParameterScale::kLog
                                ? std::abs(std::log(options.start_spread))
                                : options.start_spread;
      const double lo = std::max(lower[i], center - spread);
      const double hi = std::min(upper[i], center + spread);
      theta[i] = std::uniform_real_distribution<double>(lo, hi)(generator);
    }
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver_options, &problem, &ceres_summary);
    const bool usable = ceres_summary.IsSolutionUsable() && std::isfinite(ceres_summary.final_cost);
    const bool converged = usable && ceres_summary.termination_type == ceres::CONVERGENCE;
    if (converged) ++summary.num_converged_starts;
    if (!usable) continue;
    // A converged start beats any non-converged one; among equals the lower cost wins.
    const bool better = (converged && !best_converged) ||
                        (converged == best_converged && ceres_summary.final_cost < best_cost);
    if (better) {
      best_cost = ceres_summary.final_cost;
      best_converged = converged;
      best_theta = theta;
      best_ceres = ceres_summary;
      summary.best_start = start;
    }
  }
  for (int i = 0; i < p; ++i) {
    FittedParameter fp;
    fp.name = specs[i].name;
    fp.scale = specs[i].scale;
    fp.initial = specs[i].initial;
    fp.lower = specs[i].lower;
    fp.upper = specs[i].upper;
    result.parameters.push_back(fp);
  }
  result.band_description = BandDescription(data);
  result.num_residuals = n_residuals;
  if (best_theta.empty()) {
    summary.termination = FitTermination::kFailure;
    summary.message = "no start gave a usable solution (model non-finite or Ceres failure)";
    summary.total_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    return result;
  }
  theta = best_theta;
  summary.termination =
      best_converged ? FitTermination::kConverged : FitTermination::kNoConvergence;
  summary.message = best_ceres.message;
  summary.num_iterations = static_cast<int>(best_ceres.iterations.size());
  summary.initial_cost = best_ceres.initial_cost;
  summary.final_cost = best_ceres.final_cost;
  summary.ceres_brief_report = best_ceres.BriefReport();
  summary.ceres_full_report = best_ceres.FullReport();

  std::vector<double> values(p);
  for (int i = 0; i < p; ++i) {
    values[i] = FromTheta(theta[i], specs[i].scale);
    result.parameters[i].value = values[i];
    result.parameters[i].at_bound = NearBound(theta[i], lower[i], upper[i]);
  }

  // ---- Jacobian at the solution, residual variance, identifiability ----
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  data_problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr, &crs);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int idx = crs.rows[r]; idx < crs.rows[r + 1]; ++idx) {
      jacobian(r, crs.cols[idx]) = crs.values[idx];
    }
  }
  double ssr = 0.0;
  for (double r : residuals) ssr += r * r;
  result.residual_variance = ssr / static_cast<double>(n_residuals - p);
  const double s = std::sqrt(result.residual_variance);

  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd sigma = svd.singularValues();
  const Eigen::MatrixXd V = svd.matrixV();
  const double sigma_max = sigma.size() > 0 ? sigma(0) : 0.0;
  double weight_norm = 0.0;  // sqrt(sum of w_k^2): turns ||J v|| into an RMS per point
  for (double w : data.weights) weight_norm += w * w;
  weight_norm = std::sqrt(weight_norm);
  std::vector<bool> identifiable(p, true);
  for (int i = 0; i < p; ++i) {
    IdentifiabilityDirection d;
    d.direction.resize(p);
    int largest = 0;
    for (int j = 0; j < p; ++j) {
      if (std::abs(V(j, i)) > std::abs(V(largest, i))) largest = j;
    }
    const double sign = V(largest, i) < 0.0 ? -1.0 : 1.0;
    for (int j = 0; j < p; ++j) d.direction[j] = sign * V(j, i);
    d.singular_value = sigma(i);
    d.relative_singular_value = sigma_max > 0.0 ? sigma(i) / sigma_max : 0.0;
    d.sd = sigma(i) > 0.0 ? s / sigma(i) : std::numeric_limits<double>::infinity();
    d.rms_sensitivity = sigma(i) / weight_norm;
    d.determined = d.relative_singular_value >= options.relative_singular_value_threshold &&
                   d.sd <= options.maximum_determined_sd &&
                   d.rms_sensitivity >= options.minimum_rms_sensitivity;
    d.combination = CombinationName(d.direction, specs);
    const double normalised_sd = d.sd / std::abs(V(largest, i));
    if (d.determined) {
      d.description = d.combination + " determined (sd " +
                      (specs[largest].scale == ParameterScale::kLog
                           ? FormatNumber(100.0 * normalised_sd, 3) + " % relative"
                           : FormatNumber(normalised_sd, 3)) +
                      ")";
    } else {
      d.description = d.combination + " not determined by the data (" + result.band_description +
                      "; relative singular value " + FormatNumber(d.relative_singular_value, 3) +
                      ", RMS sensitivity " + FormatNumber(d.rms_sensitivity, 3) + ")";
      for (int j = 0; j < p; ++j) {
        if (std::abs(d.direction[j]) > options.identifiability_component_threshold) {
          identifiable[j] = false;
        }
      }
    }
    result.directions.push_back(d);
  }

  // ---- Covariance: s^2 (J'J)^+ by ceres::Covariance (dense SVD pseudo-inverse) ----
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;
  covariance_options.min_reciprocal_condition_number =
      options.relative_singular_value_threshold * options.relative_singular_value_threshold;
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks = {{theta.data(), theta.data()}};
  Eigen::MatrixXd theta_covariance = Eigen::MatrixXd::Zero(p, p);
  if (covariance.Compute(blocks, &data_problem)) {
    std::vector<double> c(static_cast<std::size_t>(p) * p);
    covariance.GetCovarianceBlock(theta.data(), theta.data(), c.data());
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) theta_covariance(i, j) = result.residual_variance * c[i * p + j];
    }
    summary.covariance_computed = true;
    summary.covariance_message =
        "ceres::Covariance DENSE_SVD, scaled by s^2 = " + FormatNumber(result.residual_variance);
  } else {
    summary.covariance_message = "ceres::Covariance failed; every parameter reported unknown";
    std::fill(identifiable.begin(), identifiable.end(), false);
  }
  result.correlation.assign(p, std::vector<double>(p, std::nan("")));
  for (int i = 0; i < p; ++i) {
    FittedParameter& fp = result.parameters[i];
    fp.identifiable = identifiable[i];
    if (!fp.identifiable) continue;
    fp.theta_sd = std::sqrt(std::max(0.0, theta_covariance(i, i)));
    fp.sd = fp.scale == ParameterScale::kLog ? fp.value * fp.theta_sd : fp.theta_sd;
  }
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      if (!identifiable[i] || !identifiable[j]) continue;
      const double denominator = std::sqrt(theta_covariance(i, i) * theta_covariance(j, j));
      result.correlation[i][j] = denominator > 0.0 ? theta_covariance(i, j) / denominator : 0.0;
    }
  }

  // ---- Fit quality ----
  result.points = CompareFrequencyResponse(model, data, values);
  const ResidualStatistics quality = SummarizeResiduals(result.points);
  result.rms_magnitude_error_db = quality.rms_magnitude_error_db;
  result.rms_phase_error_deg = quality.rms_phase_error_deg;
  result.max_abs_magnitude_error_db = quality.max_abs_magnitude_error_db;
  result.max_abs_phase_error_deg = quality.max_abs_phase_error_deg;
  summary.total_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return result;
}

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
