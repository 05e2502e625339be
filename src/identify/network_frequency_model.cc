#include "identify/network_frequency_model.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/input_error.h"
#include "model/second_order_model.h"

namespace frlq {
namespace {

double ValueOf(double x) { return x; }
double ValueOf(const FitJet& x) { return x.a; }

// |z| proxy for pivoting, on the value part only (pivot choice must not depend on derivatives).
template <typename T>
double PivotSize(const Complex<T>& z) {
  return std::abs(ValueOf(z.re)) + std::abs(ValueOf(z.im));
}

// y(jw)/u(jw) of one output, by complex Gaussian elimination with partial pivoting on the n x n
// dynamic stiffness. Same equations as SecondOrderFrequencyResponse (second_order_model.h):
//   Z(jw) = K - w^2 M + jw C + jw Kt Ke b b' / (R + jwL),   f = Kt g b / (R + jwL)
// (motor input; Z = K - w^2 M + jw C, f = b for a force input), y = (P + jw V) q. Solving the
// n x n complex system instead of the equivalent 2n x 2n real one with dynamic Eigen matrices
// is about 5x faster with Jets, which the 100 ms fit budget of the 13-state model needs; the
// unit test checks both give the same response.
template <typename T>
std::vector<Complex<T>> SolveDynamicStiffness(const SecondOrderModel<T>& model,
                                              const std::vector<double>& omega_rad_s, int output) {
  const int n = static_cast<int>(model.num_coordinates());
  std::vector<Complex<T>> Z(static_cast<std::size_t>(n) * n);
  std::vector<Complex<T>> f(n);
  std::vector<Complex<T>> out;
  out.reserve(omega_rad_s.size());
  for (const double w_double : omega_rad_s) {
    Require(w_double > 0.0, "NetworkFrequencyModel: frequencies must be > 0 rad/s");
    const T w(w_double);
    T coupling_real(0.0), coupling_imag(0.0), force_real(1.0), force_imag(0.0);
    if (model.has_motor()) {
      const T R = model.resistance_ohm;
      const T L = model.inductance_h;
      const T denominator = R * R + w * w * L * L;
      const T coupling = model.torque_n_m_a * model.back_emf_v_s_rad;
      coupling_real = coupling * w * w * L / denominator;
      coupling_imag = coupling * w * R / denominator;
      const T gain = model.torque_n_m_a * model.amplifier_gain;
      force_real = gain * R / denominator;
      force_imag = -gain * w * L / denominator;
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const T bb = model.b(i) * model.b(j);
        Z[i * n + j] = {model.K(i, j) - w * w * model.M(i, j) + coupling_real * bb,
                        w * model.C(i, j) + coupling_imag * bb};
      }
      f[i] = {force_real * model.b(i), force_imag * model.b(i)};
    }
    for (int k = 0; k < n; ++k) {
      int pivot = k;
      for (int i = k + 1; i < n; ++i) {
        if (PivotSize(Z[i * n + k]) > PivotSize(Z[pivot * n + k])) pivot = i;
      }
      if (pivot != k) {
        for (int j = k; j < n; ++j) std::swap(Z[k * n + j], Z[pivot * n + j]);
        std::swap(f[k], f[pivot]);
      }
      for (int i = k + 1; i < n; ++i) {
        if (PivotSize(Z[i * n + k]) == 0.0) continue;
        const Complex<T> factor = Z[i * n + k] / Z[k * n + k];
        for (int j = k + 1; j < n; ++j) Z[i * n + j] = Z[i * n + j] - factor * Z[k * n + j];
        f[i] = f[i] - factor * f[k];
      }
    }
    for (int k = n - 1; k >= 0; --k) {
      Complex<T> sum = f[k];
      for (int j = k + 1; j < n; ++j) sum = sum - Z[k * n + j] * f[j];
      f[k] = sum / Z[k * n + k];  // f now holds q
    }
    Complex<T> y{T(0.0), T(0.0)};
    for (int j = 0; j < n; ++j) {
      const Complex<T> row{model.output_position(output, j), w * model.output_velocity(output, j)};
      y = y + row * f[j];
    }
    out.push_back(y);
  }
  return out;
}

}  // namespace

NetworkFrequencyModel::NetworkFrequencyModel(MechanicalNetwork network,
                                             std::vector<std::string> free_parameters,
                                             const std::string& output_name,
                                             Eigen::VectorXd base_parameters)
    : network_(std::move(network)),
      free_parameters_(std::move(free_parameters)),
      base_(std::move(base_parameters)),
      output_name_(output_name) {
  if (base_.size() == 0) base_ = network_.nominal_parameters();
  if (base_.size() != network_.num_parameters()) {
    throw InputError(network_.file(), "base parameters", std::to_string(base_.size()),
                     std::to_string(network_.num_parameters()) + " values (one per parameter)");
  }
  for (const std::string& name : free_parameters_) {
    const Eigen::Index index = network_.ParameterIndex(name);  // throws InputError when unknown
    if (std::find(free_indices_.begin(), free_indices_.end(), index) != free_indices_.end()) {
      throw InputError(network_.file(), "free parameters", name, "each parameter listed once");
    }
    free_indices_.push_back(index);
  }
  const std::vector<std::string> outputs = network_.output_names();
  const auto it = std::find(outputs.begin(), outputs.end(), output_name);
  if (it == outputs.end()) {
    std::string list;
    for (const auto& o : outputs) list += (list.empty() ? "" : ", ") + o;
    throw InputError(network_.file(), "output", output_name,
                     "an output of the model (" + list + ")");
  }
  output_ = static_cast<int>(it - outputs.begin());
}

namespace {
bool SameValue(double a, double b) { return a == b; }
bool SameValue(const FitJet& a, const FitJet& b) { return a.a == b.a && a.v == b.v; }
}  // namespace

template <typename T>
const SecondOrderModel<T>& NetworkFrequencyModel::Assemble(const std::vector<T>& parameters) const {
  AssemblyCache<T>& cache = [this]() -> AssemblyCache<T>& {
    if constexpr (std::is_same_v<T, double>) {
      return double_cache_;
    } else {
      return jet_cache_;
    }
  }();
  bool same = cache.valid && cache.parameters.size() == parameters.size();
  for (std::size_t i = 0; same && i < parameters.size(); ++i) {
    same = SameValue(cache.parameters[i], parameters[i]);
  }
  if (same) return cache.model;
  Eigen::Matrix<T, Eigen::Dynamic, 1> p(base_.size());
  for (Eigen::Index i = 0; i < base_.size(); ++i) p[i] = T(base_[i]);
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = parameters[i];
  cache.model = network_.AssembleSecondOrder<T>(p);
  cache.parameters = parameters;
  cache.valid = true;
  return cache.model;
}

template <typename T>
std::vector<Complex<T>> NetworkFrequencyModel::EvaluateTemplate(
    const std::vector<T>& parameters, const std::vector<double>& omega_rad_s) const {
  Require(parameters.size() == free_indices_.size(),
          "NetworkFrequencyModel: " + std::to_string(parameters.size()) + " values for " +
              std::to_string(free_indices_.size()) + " free parameters");
  return SolveDynamicStiffness<T>(Assemble(parameters), omega_rad_s, output_);
}

std::vector<Complex<double>> NetworkFrequencyModel::Evaluate(
    const std::vector<double>& parameters, const std::vector<double>& omega_rad_s) const {
  return EvaluateTemplate(parameters, omega_rad_s);
}

std::vector<Complex<FitJet>> NetworkFrequencyModel::Evaluate(
    const std::vector<FitJet>& parameters, const std::vector<double>& omega_rad_s) const {
  return EvaluateTemplate(parameters, omega_rad_s);
}

Eigen::VectorXd NetworkFrequencyModel::FullParameters(
    const std::vector<double>& free_values) const {
  Require(free_values.size() == free_indices_.size(),
          "NetworkFrequencyModel::FullParameters: wrong number of values");
  Eigen::VectorXd p = base_;
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = free_values[i];
  return p;
}

std::vector<double> NetworkFrequencyModel::BaseFreeValues() const {
  std::vector<double> values;
  for (const Eigen::Index index : free_indices_) values.push_back(base_[index]);
  return values;
}

}  // namespace frlq
