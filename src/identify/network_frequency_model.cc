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

double ValuePart(double x) { return x; }
double ValuePart(const FitJet& x) { return x.a; }
double DerivativePart(double, int) { return 0.0; }
double DerivativePart(const FitJet& x, int k) { return x.v[k]; }

// The first-order system of one output, x = [q; q'; i] (motor) or [q; q'] (force input):
//   M q'' + C q' + K q = Kt b i (motor) or b u;   L i' = -R i - Ke b'q' + g u;   y = P q + V q'
// and its derivatives along the Jet directions (none for doubles). M^-1 and its derivative
// d(M^-1) = -M^-1 dM M^-1 are formed from the value part.
template <typename T>
LinearSensitivityModel StateSpaceSensitivity(const SecondOrderModel<T>& model, int output) {
  const Eigen::Index n = model.num_coordinates();
  const Eigen::Index ns = 2 * n + (model.has_motor() ? 1 : 0);
  constexpr int kDirections = std::is_same_v<T, double> ? 0 : kFitJetStride;
  // part(x, -1) = value, part(x, k) = derivative k.
  const auto part = [](const T& x, int k) { return k < 0 ? ValuePart(x) : DerivativePart(x, k); };
  const auto matrix_part = [&](const auto& m, int k) {
    Eigen::MatrixXd out(m.rows(), m.cols());
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = part(m(i, j), k);
    }
    return out;
  };
  const Eigen::MatrixXd M0 = matrix_part(model.M, -1);
  const Eigen::MatrixXd Minv0 = M0.inverse();
  // Builds A, B, C for component k (-1: value; k >= 0: derivative, by the product rule).
  const auto build = [&](int k, Eigen::MatrixXd* A, Eigen::VectorXd* B, Eigen::RowVectorXd* C) {
    const Eigen::MatrixXd K0 = matrix_part(model.K, -1), C0 = matrix_part(model.C, -1);
    const Eigen::VectorXd b0 = matrix_part(model.b, -1);
    Eigen::MatrixXd Minv = Minv0, dMinv = Eigen::MatrixXd::Zero(n, n);
    if (k >= 0) dMinv = -Minv0 * matrix_part(model.M, k) * Minv0;
    // d(X Y) = dX Y + X dY with X = M^-1.
    const auto product = [&](const Eigen::MatrixXd& Y0, const Eigen::MatrixXd& dY) {
      return k < 0 ? Eigen::MatrixXd(Minv * Y0) : Eigen::MatrixXd(dMinv * Y0 + Minv * dY);
    };
    const Eigen::MatrixXd dK = k < 0 ? K0 : matrix_part(model.K, k);
    const Eigen::MatrixXd dC = k < 0 ? C0 : matrix_part(model.C, k);
    const Eigen::MatrixXd db = k < 0 ? Eigen::MatrixXd(b0) : matrix_part(model.b, k);
    *A = Eigen::MatrixXd::Zero(ns, ns);
    *B = Eigen::VectorXd::Zero(ns);
    *C = Eigen::RowVectorXd::Zero(ns);
    if (k < 0) A->block(0, n, n, n) = Eigen::MatrixXd::Identity(n, n);
    A->block(n, 0, n, n) = -product(K0, dK);
    A->block(n, n, n, n) = -product(C0, dC);
    const Eigen::VectorXd Minvb = product(b0, db);
    if (model.has_motor()) {
      // Products of scalars: value or first-order derivative of a*b/c etc. via Jets directly.
      const T kt_b_scale = model.torque_n_m_a;
      const T inv_L = T(1.0) / model.inductance_h;
      const T r_over_l = model.resistance_ohm * inv_L;
      const T ke_over_l = model.back_emf_v_s_rad * inv_L;
      const T g_over_l = model.amplifier_gain * inv_L;
      const double kt = part(kt_b_scale, -1);
      const double dkt = k < 0 ? 0.0 : part(kt_b_scale, k);
      A->block(n, 2 * n, n, 1) = k < 0 ? Eigen::MatrixXd(kt * Minvb)
                                       : Eigen::MatrixXd(dkt * (Minv0 * b0) + kt * Minvb);
      (*A)(2 * n, 2 * n) = -part(r_over_l, k);
      const double kel = part(ke_over_l, -1);
      const double dkel = k < 0 ? 0.0 : part(ke_over_l, k);
      const Eigen::VectorXd back = k < 0 ? Eigen::VectorXd(kel * b0)
                                         : Eigen::VectorXd(dkel * b0 + kel * db);
      A->block(2 * n, n, 1, n) = -back.transpose();
      (*B)(2 * n) = part(g_over_l, k);
    } else {
      B->segment(n, n) = Minvb;
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      (*C)(j) = part(model.output_position(output, j), k);
      (*C)(n + j) = part(model.output_velocity(output, j), k);
    }
  };
  LinearSensitivityModel out;
  build(-1, &out.A, &out.B, &out.C);
  for (int k = 0; k < kDirections; ++k) {
    Eigen::MatrixXd A;
    Eigen::VectorXd B;
    Eigen::RowVectorXd C;
    build(k, &A, &B, &C);
    out.dA.push_back(A);
    out.dB.push_back(B);
    out.dC.push_back(C);
  }
  return out;
}

}  // namespace

NetworkFrequencyModel::NetworkFrequencyModel(MechanicalNetwork network,
                                             std::vector<std::string> free_parameters,
                                             const std::string& output_name,
                                             Eigen::VectorXd base_parameters,
                                             EvaluationMethod method)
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
  method_ = method;
}

namespace {
bool SameValue(double a, double b) { return a == b; }
bool SameValue(const FitJet& a, const FitJet& b) { return a.a == b.a && a.v == b.v; }
}  // namespace

template <typename T>
NetworkFrequencyModel::AssemblyCache<T>& NetworkFrequencyModel::Assemble(
    const std::vector<T>& parameters) const {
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
  if (same) return cache;
  Eigen::Matrix<T, Eigen::Dynamic, 1> p(base_.size());
  for (Eigen::Index i = 0; i < base_.size(); ++i) p[i] = T(base_[i]);
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = parameters[i];
  cache.model = network_.AssembleSecondOrder<T>(p);
  cache.parameters = parameters;
  cache.valid = true;
  cache.modal.reset();
  cache.modal_tried = false;
  return cache;
}

template <typename T>
std::vector<Complex<T>> NetworkFrequencyModel::EvaluateTemplate(
    const std::vector<T>& parameters, const std::vector<double>& omega_rad_s) const {
  Require(parameters.size() == free_indices_.size(),
          "NetworkFrequencyModel: " + std::to_string(parameters.size()) + " values for " +
              std::to_string(free_indices_.size()) + " free parameters");
  AssemblyCache<T>& cache = Assemble(parameters);
  if (method_ == EvaluationMethod::kModal) {
    for (const double w : omega_rad_s) {
      Require(w > 0.0, "NetworkFrequencyModel: frequencies must be > 0 rad/s");
    }
    if (!cache.modal_tried) {
      cache.modal_tried = true;
      auto modal = std::make_shared<const ModalFrequencyResponse>(
          StateSpaceSensitivity(cache.model, output_));
      if (modal->valid()) cache.modal = std::move(modal);
    }
    if (cache.modal) {
      // Frequencies where the modal sum would cancel are solved directly and spliced in.
      const std::vector<bool> accurate = cache.modal->Accurate(omega_rad_s);
      std::vector<double> direct_omega;
      for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
        if (!accurate[k]) direct_omega.push_back(omega_rad_s[k]);
      }
      if (direct_omega.size() == omega_rad_s.size()) {
        return SolveDynamicStiffness<T>(cache.model, omega_rad_s, output_);
      }
      const std::vector<Complex<T>> direct =
          direct_omega.empty() ? std::vector<Complex<T>>()
                               : SolveDynamicStiffness<T>(cache.model, direct_omega, output_);
      std::vector<Complex<T>> out;
      out.reserve(omega_rad_s.size());
      std::size_t next_direct = 0;
      if constexpr (std::is_same_v<T, double>) {
        const auto r = cache.modal->Response(omega_rad_s);
        for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
          out.push_back(accurate[k] ? Complex<double>{r[k].real(), r[k].imag()}
                                    : direct[next_direct++]);
        }
      } else {
        const auto r = cache.modal->ResponseAndDerivatives(omega_rad_s);
        for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
          if (!accurate[k]) {
            out.push_back(direct[next_direct++]);
            continue;
          }
          FitJet re(r.value[k].real()), im(r.value[k].imag());
          for (int d = 0; d < kFitJetStride; ++d) {
            re.v[d] = r.derivative[k][d].real();
            im.v[d] = r.derivative[k][d].imag();
          }
          out.push_back({re, im});
        }
      }
      return out;
    }
  }
  return SolveDynamicStiffness<T>(cache.model, omega_rad_s, output_);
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
