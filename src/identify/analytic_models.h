// Small analytic frequency-response models (functors for TemplatedFrequencyResponseModel).
//
// They serve as oracles for the fitting machinery (closed-form responses and sensitivities) and
// as examples of the model interface. All frequencies in rad/s.
#pragma once

#include <string>
#include <vector>

#include "core/input_error.h"
#include "identify/frequency_model.h"

namespace frlq {

/// H(s) = K / (s (s + a)): the rigid-body-with-damping form of a belt axis design model.
/// Parameters [K, a] (K in output units / (input units s^2), a in rad/s).
struct IntegratorWithPoleModel {
  std::vector<std::string> ParameterNames() const { return {"K", "a"}; }
  template <typename T>
  std::vector<Complex<T>> operator()(const std::vector<T>& p,
                                     const std::vector<double>& omega_rad_s) const {
    Require(p.size() == 2, "IntegratorWithPoleModel: needs 2 parameters");
    std::vector<Complex<T>> out;
    out.reserve(omega_rad_s.size());
    for (const double w : omega_rad_s) {
      // s (s + a) at s = jw: -w^2 + j w a.
      const Complex<T> denominator{T(-w * w), T(w) * p[1]};
      out.push_back(Complex<T>{p[0], T(0.0)} / denominator);
    }
    return out;
  }
};

/// H(s) = 1 / (m s^2 + c s + k): displacement per force of a mass-spring-damper.
/// Parameters [m, c, k] (kg, N s/m, N/m).
struct MassSpringDamperModel {
  std::vector<std::string> ParameterNames() const { return {"m", "c", "k"}; }
  template <typename T>
  std::vector<Complex<T>> operator()(const std::vector<T>& p,
                                     const std::vector<double>& omega_rad_s) const {
    Require(p.size() == 3, "MassSpringDamperModel: needs 3 parameters");
    std::vector<Complex<T>> out;
    out.reserve(omega_rad_s.size());
    for (const double w : omega_rad_s) {
      const Complex<T> denominator{p[2] - T(w * w) * p[0], T(w) * p[1]};
      out.push_back(Complex<T>{T(1.0), T(0.0)} / denominator);
    }
    return out;
  }
};

/// H(s) = k_a k_b / (s (s + a)): two gains that the data can only determine as a product
/// (the identifiability test case). Parameters [k_a, k_b, a].
struct ProductGainModel {
  std::vector<std::string> ParameterNames() const { return {"k_a", "k_b", "a"}; }
  template <typename T>
  std::vector<Complex<T>> operator()(const std::vector<T>& p,
                                     const std::vector<double>& omega_rad_s) const {
    Require(p.size() == 3, "ProductGainModel: needs 3 parameters");
    return IntegratorWithPoleModel{}(std::vector<T>{p[0] * p[1], p[2]}, omega_rad_s);
  }
};

}  // namespace frlq
