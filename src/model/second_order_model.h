// A linear mechanical network in second-order form, with an optional DC motor, and its frequency
// response computed directly on that form.
//
//   M q'' + C q' + K q = Kt * b * i          (motor input)     or   = b * u   (direct input)
//   L i' + R i + Ke * b' q' = g * u          (armature circuit; g = amplifier gain, V per unit u)
//   y_k = P_k q + V_k q'                     (output k: position row P_k, velocity row V_k)
//
// q are the generalized coordinates (m or rad) in declaration order; b is the transmission from
// the coordinates to the motor shaft (theta_shaft = b' q), so the motor torque Kt*i acts as the
// generalized force Kt*i*b and the back-emf is Ke * b' q'.
//
// Everything is templated on the scalar T so that identification can instantiate it with
// ceres::Jet (this header does not include Ceres; any T with +, -, *, /, abs, comparison and
// Eigen::NumTraits works).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "linear/state_space.h"

namespace frlq {

enum class InputKind {
  kMotor,  ///< command u -> amplifier -> armature voltage g*u -> current state -> torque
  kForce,  ///< command u is a generalized force/torque b*u directly (no current state)
};

template <typename T>
struct SecondOrderModel {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

  Matrix M;  ///< n×n mass/inertia matrix, symmetric positive definite (kg, kg·m²)
  Matrix C;  ///< n×n viscous damping, symmetric positive semidefinite (N·s/m, N·m·s/rad)
  Matrix K;  ///< n×n stiffness, symmetric positive semidefinite (N/m, N·m/rad)

  InputKind input_kind = InputKind::kMotor;
  Vector b;  ///< n: input/motor-shaft transmission (see header comment)
  // Motor data (used only when input_kind == kMotor).
  T resistance_ohm = T(1.0);    ///< R_a > 0
  T inductance_h = T(0.0);      ///< L_a > 0 (the current state requires it)
  T back_emf_v_s_rad = T(0.0);  ///< K_e
  T torque_n_m_a = T(0.0);      ///< K_t
  T amplifier_gain = T(1.0);    ///< g: armature volts per unit of command u

  Matrix output_position;  ///< p×n rows P_k
  Matrix output_velocity;  ///< p×n rows V_k

  // Names (physical, with units in the suffix).
  std::vector<std::string> coordinate_names;      ///< n, e.g. "carriage"
  std::vector<std::string> position_state_names;  ///< n, e.g. "slide_position_m"
  std::vector<std::string> velocity_state_names;  ///< n, e.g. "slide_velocity_m_s"
  std::string current_state_name = "armature_current_a";
  std::string input_name = "command";
  std::vector<std::string> output_names;  ///< p
  std::vector<std::string> output_units;  ///< p, e.g. "m", "m/s"

  Eigen::Index num_coordinates() const { return M.rows(); }
  Eigen::Index num_outputs() const { return output_position.rows(); }
  bool has_motor() const { return input_kind == InputKind::kMotor; }
};

/// Converts to state space (T = double only). State order: the armature current first (motor
/// input only), then (position, velocity) of each coordinate in declaration order. One input
/// (the command u), p outputs, D = 0, names filled from the model. Throws ContractError when M is
/// singular or the shapes are inconsistent.
StateSpace SecondOrderToStateSpace(const SecondOrderModel<double>& model);

/// Real and imaginary part of a complex response value (std::complex<Jet> is not usable).
template <typename T>
struct ComplexResponse {
  T real;
  T imag;
};

/// Frequency response y_output(jw)/u(jw) at each omega_rad_s (all must be > 0: the rigid-body
/// mode makes K singular at w = 0). Solves the dynamic stiffness
///   Z(jw) q = f(jw),  Z = K - w² M + jw C + jw Kt Ke b b'/(R + jwL),  f = Kt g b/(R + jwL)
/// (motor; the current is eliminated) or Z = K - w² M + jw C, f = b (force input), as the REAL
/// 2n×2n system [Zr -Zi; Zi Zr][qr; qi] = [fr; fi] with Eigen's PartialPivLU, and returns
/// y = (P + jw V) q. Throws ContractError on a bad output index or a non-positive frequency.
template <typename T>
std::vector<ComplexResponse<T>> SecondOrderFrequencyResponse(const SecondOrderModel<T>& model,
                                                             const std::vector<double>& omega_rad_s,
                                                             int output);

// ---- implementation of the template ----

template <typename T>
std::vector<ComplexResponse<T>> SecondOrderFrequencyResponse(const SecondOrderModel<T>& model,
                                                             const std::vector<double>& omega_rad_s,
                                                             int output) {
  using Matrix = typename SecondOrderModel<T>::Matrix;
  using Vector = typename SecondOrderModel<T>::Vector;
  const Eigen::Index n = model.num_coordinates();
  Require(output >= 0 && output < model.num_outputs(),
          "SecondOrderFrequencyResponse: output index " + std::to_string(output) +
              " out of range (model has " + std::to_string(model.num_outputs()) + " outputs)");
  Require(model.b.size() == n, "SecondOrderFrequencyResponse: b has the wrong size");
  std::vector<ComplexResponse<T>> result;
  result.reserve(omega_rad_s.size());
  Matrix Z(2 * n, 2 * n);
  Vector f(2 * n);
  for (const double w_double : omega_rad_s) {
    Require(w_double > 0.0, "SecondOrderFrequencyResponse: frequencies must be > 0 rad/s");
    const T w(w_double);
    const Matrix real_part = model.K - (w * w) * model.M;
    Matrix imag_part = w * model.C;
    Matrix real_total = real_part;
    Vector force_real(n), force_imag(n);
    if (model.has_motor()) {
      // jw/(R + jwL) = (w² L + jwR)/(R² + w² L²);  1/(R + jwL) = (R - jwL)/(R² + w² L²).
      const T R = model.resistance_ohm;
      const T L = model.inductance_h;
      const T denominator = R * R + w * w * L * L;
      const T coupling = model.torque_n_m_a * model.back_emf_v_s_rad;
      const Matrix bbt = model.b * model.b.transpose();
      real_total += (coupling * w * w * L / denominator) * bbt;
      imag_part += (coupling * w * R / denominator) * bbt;
      const T gain = model.torque_n_m_a * model.amplifier_gain;
      force_real = (gain * R / denominator) * model.b;
      force_imag = (-gain * w * L / denominator) * model.b;
    } else {
      force_real = model.b;
      force_imag = Vector::Zero(n);
    }
    Z.topLeftCorner(n, n) = real_total;
    Z.topRightCorner(n, n) = -imag_part;
    Z.bottomLeftCorner(n, n) = imag_part;
    Z.bottomRightCorner(n, n) = real_total;
    f.head(n) = force_real;
    f.tail(n) = force_imag;
    const Vector q = Eigen::PartialPivLU<Matrix>(Z).solve(f);
    const Vector q_real = q.head(n);
    const Vector q_imag = q.tail(n);
    // y = (P + jwV)(qr + j qi) = (P qr - w V qi) + j (P qi + w V qr)
    const auto P = model.output_position.row(output);
    const auto V = model.output_velocity.row(output);
    const T y_real = (P * q_real).value() - w * (V * q_imag).value();
    const T y_imag = (P * q_imag).value() + w * (V * q_real).value();
    result.push_back(ComplexResponse<T>{y_real, y_imag});
  }
  return result;
}

}  // namespace frlq
