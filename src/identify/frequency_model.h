// The model interface that frequency-response fitting works against.
//
// A FrequencyResponseModel maps a vector of named physical parameters p (in the model's units,
// e.g. N/m, N·s/m, V/V) to the response H(j omega; p) of one output to one input. It is
// evaluated both with doubles and with ceres::Jet<double, kFitJetStride>, so that Ceres
// differentiates it automatically (DynamicAutoDiffCostFunction with that stride).
//
// Write a model as a functor with a templated call operator and wrap it in
// TemplatedFrequencyResponseModel:
//
//   struct Integrator {                      // H = K / (s (s + a)),  p = [K, a]
//     std::vector<std::string> ParameterNames() const { return {"K", "a"}; }
//     template <typename T>
//     std::vector<Complex<T>> operator()(const std::vector<T>& p,
//                                        const std::vector<double>& omega) const;
//   };
//   TemplatedFrequencyResponseModel<Integrator> model{Integrator{}};
#pragma once

#include <ceres/jet.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace frlq {

/// Number of derivative directions carried per Jet evaluation. The shipped axis problem fits free up to ~8
/// parameters, so one pass of the model per residual evaluation covers them all; more parameters
/// are handled by Ceres in several passes.
inline constexpr int kFitJetStride = 8;
using FitJet = ceres::Jet<double, kFitJetStride>;

/// A complex number over any scalar (std::complex<T> is only specified for float types, so it
/// is not used with ceres::Jet).
template <typename T>
struct Complex {
  T re{};
  T im{};
};

template <typename T>
Complex<T> operator+(const Complex<T>& a, const Complex<T>& b) {
  return {a.re + b.re, a.im + b.im};
}
template <typename T>
Complex<T> operator-(const Complex<T>& a, const Complex<T>& b) {
  return {a.re - b.re, a.im - b.im};
}
template <typename T>
Complex<T> operator*(const Complex<T>& a, const Complex<T>& b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
template <typename T>
Complex<T> operator/(const Complex<T>& a, const Complex<T>& b) {
  // Smith's algorithm: avoids overflow when |b| is large or small (stiff models span 1e-6..1e10).
  using std::abs;
  if (abs(b.re) >= abs(b.im)) {
    const T r = b.im / b.re;
    const T d = b.re + b.im * r;
    return {(a.re + a.im * r) / d, (a.im - a.re * r) / d};
  }
  const T r = b.re / b.im;
  const T d = b.re * r + b.im;
  return {(a.re * r + a.im) / d, (a.im * r - a.re) / d};
}

/// Abstract model: evaluated with doubles (fit results, reports) and with Jets (derivatives).
class FrequencyResponseModel {
 public:
  virtual ~FrequencyResponseModel() = default;
  /// Names of the parameters, in the order of the parameter vectors passed to Evaluate.
  virtual std::vector<std::string> ParameterNames() const = 0;
  /// H(j omega_k; p) for each omega_k (rad/s). `parameters` has ParameterNames().size() entries.
  virtual std::vector<Complex<double>> Evaluate(const std::vector<double>& parameters,
                                                const std::vector<double>& omega_rad_s) const = 0;
  virtual std::vector<Complex<FitJet>> Evaluate(const std::vector<FitJet>& parameters,
                                                const std::vector<double>& omega_rad_s) const = 0;
};

/// Adapts a functor with `ParameterNames()` and a templated
/// `operator()(const std::vector<T>&, const std::vector<double>&) -> std::vector<Complex<T>>`.
template <typename Functor>
class TemplatedFrequencyResponseModel final : public FrequencyResponseModel {
 public:
  explicit TemplatedFrequencyResponseModel(Functor functor) : functor_(std::move(functor)) {}
  std::vector<std::string> ParameterNames() const override { return functor_.ParameterNames(); }
  std::vector<Complex<double>> Evaluate(const std::vector<double>& parameters,
                                        const std::vector<double>& omega_rad_s) const override {
    return functor_(parameters, omega_rad_s);
  }
  std::vector<Complex<FitJet>> Evaluate(const std::vector<FitJet>& parameters,
                                        const std::vector<double>& omega_rad_s) const override {
    return functor_(parameters, omega_rad_s);
  }
  const Functor& functor() const { return functor_; }

 private:
  Functor functor_;
};

}  // namespace frlq
