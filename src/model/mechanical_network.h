// A declarative lumped-parameter mechanical network (YAML), assembled from energy.
//
// File format (all keys checked; unknown keys are errors):
//
//   name: belt_axis                       # optional text
//   description: ...                      # optional text
//   parameters:                           # every number of the model lives here
//     J_m: {value: 0.00396, unit: kg*m^2, description: "motor inertia (Table 1)"}
//     ...
//   coordinates:                          # generalized coordinates, in state order
//     - name: motor                       # states motor_angle_rad, motor_rate_rad_s
//       kind: rotational                  # rotational (rad) | translational (m)
//       inertia: "J_m + J_p / GR^2"       # expression (kg*m^2 or kg); must be > 0
//       symbol: theta_m                   # optional, the paper's symbol
//       group: drive                      # optional, used to name modes ("drive: ...")
//       description: ...                  # optional
//   springs:                              # potential energy 1/2 k (c_i q_i - c_j q_j)^2
//     - name: belt_return_run
//       between: [motor, pulley2]         # two coordinates, or [coordinate, ground]
//       ratios: ["R / GR", R]             # transmission coefficients c_i, c_j (default 1, 1)
//       stiffness: "..."                  # expression, N/m (>= 0), or instead:
//       axial_rigidity: belt_EA_N         #   EA (N) and
//       length: "L_half + stroke_offset_m"    # length (m, > 0): k = EA / length
//   dampers:                              # dissipation 1/2 b (c_i q_i' - c_j q_j')^2
//     - {name: ..., between: [...], ratios: [...], damping: "..."}   # N*s/m (>= 0)
//   motor:                                # optional DC motor (adds the current state), or
//     coordinate: motor                   # the coordinate it drives
//     ratio: 1                            # theta_shaft = ratio * q (default 1)
//     resistance: R_a                     # ohm, > 0
//     inductance: L_a                     # H, > 0
//     back_emf: K_e                       # V*s/rad
//     torque_constant: K_t                # N*m/A
//     amplifier_gain: amplifier_gain      # armature V per unit of command (default 1)
//   force_input: {coordinate: x, ratio: 1}   # alternative to motor: u is a force/torque
//   outputs:
//     - name: motor_position_m            # unique
//       quantity: position                # position | velocity
//       coordinate: motor
//       scale: "R / GR"                   # y = scale * (q - q_relative_to), default 1
//       relative_to: beam3                # optional second coordinate
//       unit: m
//       description: ...
//
// Expressions are ParameterExpression text (see parameter_expression.h); a bare number is an
// expression too. The name "ground" is reserved (the fixed frame). Every parameter must be used
// by some expression, every coordinate must have at least one spring, damper or input on it.
//
// Load-time errors (InputError naming file, key and value): unknown key, missing key, duplicate
// name (parameter, coordinate, element, output), unknown coordinate or parameter, unused
// parameter or coordinate, non-positive inertia, negative stiffness/damping, non-positive length,
// resistance or inductance, singular mass matrix, neither or both of motor and force_input.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "linear/state_space.h"
#include "model/parameter_expression.h"
#include "model/second_order_model.h"

namespace frlq {

struct ModelParameter {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string description;
};

enum class CoordinateKind { kTranslational, kRotational };

class MechanicalNetwork {
 public:
  /// Loads and validates a network description (see the file format above).
  static MechanicalNetwork LoadFile(const std::string& path);
  /// Same from text; `file_label` is used in error messages.
  static MechanicalNetwork LoadString(const std::string& text, const std::string& file_label);

  // ---- parameters ----
  const std::vector<std::string>& parameter_names() const { return parameter_names_; }
  const std::vector<ModelParameter>& parameters() const { return parameters_; }
  Eigen::Index num_parameters() const { return static_cast<Eigen::Index>(parameters_.size()); }
  /// Nominal values from the file, in parameter_names() order.
  Eigen::VectorXd nominal_parameters() const;
  /// Index of the named parameter; throws InputError("", "parameter", name, list) when unknown.
  Eigen::Index ParameterIndex(const std::string& name) const;
  bool HasParameter(const std::string& name) const;
  /// Replaces the nominal value of a parameter (subsequent AssembleStateSpace() uses it).
  /// Throws InputError when the name is unknown.
  void SetNominalParameter(const std::string& name, double value);
  /// Checks that p gives a physical model (positive inertias, lengths, R, L; non-negative
  /// stiffness and damping; finite values). Returns "" when fine, else a message naming the
  /// element, the key, the expression and its value.
  std::string ValidateParameters(const Eigen::VectorXd& p) const;

  // ---- structure ----
  const std::string& name() const { return name_; }
  const std::string& file() const { return file_; }
  Eigen::Index num_coordinates() const { return static_cast<Eigen::Index>(coordinates_.size()); }
  /// Coordinate names in declaration (state) order.
  std::vector<std::string> coordinate_names() const;
  std::vector<std::string> output_names() const;
  bool has_motor() const { return input_kind_ == InputKind::kMotor; }
  /// 2n (+1 with a motor).
  Eigen::Index num_states() const { return 2 * num_coordinates() + (has_motor() ? 1 : 0); }

  // ---- assembly ----
  /// M, C, K, motor data and output rows at parameters p (p.size() == num_parameters()).
  /// No physical validation (call ValidateParameters for that); works for T = ceres::Jet.
  template <typename T>
  SecondOrderModel<T> AssembleSecondOrder(const Eigen::Matrix<T, Eigen::Dynamic, 1>& p) const;
  /// State space at p (see SecondOrderToStateSpace for the state order). Throws InputError
  /// when ValidateParameters(p) fails.
  StateSpace AssembleStateSpace(const Eigen::VectorXd& p) const;
  /// State space at the nominal parameters.
  StateSpace AssembleStateSpace() const;

  /// Evaluated element coefficients at p, for reports: name -> (value, unit), e.g.
  /// "belt_pulley1_carriage" -> (1.544e7, "N/m").
  struct ElementValue {
    std::string name;
    std::string kind;  ///< "spring", "damper" or "inertia"
    double value = 0.0;
    std::string unit;
  };
  std::vector<ElementValue> ElementValues(const Eigen::VectorXd& p) const;

  // ---- description (public for the templates; treat as read-only) ----
  struct Coordinate {
    std::string name, symbol, group, description;
    CoordinateKind kind = CoordinateKind::kTranslational;
    ParameterExpression inertia;
    std::string source_key;  ///< e.g. "coordinates[2]" (for error messages)
    int source_line = -1;
  };
  struct Connection {
    std::string name;
    bool is_spring = true;
    int first = -1, second = -1;  ///< coordinate indices; second == -1 means ground
    ParameterExpression first_ratio, second_ratio;
    ParameterExpression coefficient;  ///< stiffness, damping, or EA when has_length
    bool has_length = false;
    ParameterExpression length;  ///< k = coefficient / length when has_length
    std::string source_key;      ///< e.g. "springs[0]"
    int source_line = -1;
  };
  struct Input {
    int coordinate = -1;
    ParameterExpression ratio;
    ParameterExpression resistance, inductance, back_emf, torque_constant, amplifier_gain;
    std::string source_key;  ///< "motor" or "force_input"
    int source_line = -1;
  };
  enum class OutputQuantity { kPosition, kVelocity };
  struct Output {
    std::string name, unit, description;
    OutputQuantity quantity = OutputQuantity::kPosition;
    int coordinate = -1;
    int relative_to = -1;  ///< -1 = against ground
    ParameterExpression scale;
  };
  const std::vector<Coordinate>& coordinates() const { return coordinates_; }
  const std::vector<Connection>& connections() const { return connections_; }
  const Input& input() const { return input_; }
  InputKind input_kind() const { return input_kind_; }
  const std::vector<Output>& outputs() const { return outputs_; }

 private:
  std::string name_, file_;
  std::vector<ModelParameter> parameters_;
  std::vector<std::string> parameter_names_;
  std::vector<Coordinate> coordinates_;
  std::vector<Connection> connections_;
  InputKind input_kind_ = InputKind::kMotor;
  Input input_;
  std::vector<Output> outputs_;
  friend class MechanicalNetworkLoader;
};

/// Name of the position / velocity state of a coordinate: "<name>_position_m" and
/// "<name>_velocity_m_s" (translational) or "<name>_angle_rad" and "<name>_rate_rad_s".
std::string PositionStateName(const MechanicalNetwork::Coordinate& coordinate);
std::string VelocityStateName(const MechanicalNetwork::Coordinate& coordinate);

// ---- implementation of the template ----

template <typename T>
SecondOrderModel<T> MechanicalNetwork::AssembleSecondOrder(
    const Eigen::Matrix<T, Eigen::Dynamic, 1>& p) const {
  using Matrix = typename SecondOrderModel<T>::Matrix;
  using Vector = typename SecondOrderModel<T>::Vector;
  Require(p.size() == num_parameters(),
          "MechanicalNetwork::AssembleSecondOrder: parameter vector has " +
              std::to_string(p.size()) + " entries, expected " + std::to_string(num_parameters()));
  const Eigen::Index n = num_coordinates();
  SecondOrderModel<T> model;
  model.M = Matrix::Zero(n, n);
  model.C = Matrix::Zero(n, n);
  model.K = Matrix::Zero(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Coordinate& coordinate = coordinates_[static_cast<std::size_t>(k)];
    model.M(k, k) = coordinate.inertia.template Evaluate<T>(p);
    model.coordinate_names.push_back(coordinate.name);
    model.position_state_names.push_back(PositionStateName(coordinate));
    model.velocity_state_names.push_back(VelocityStateName(coordinate));
  }
  // Each element contributes 1/2 c (a q_i - b q_j)^2: c [a² -ab; -ab b²] on rows/cols (i, j).
  for (const Connection& connection : connections_) {
    T value = connection.coefficient.template Evaluate<T>(p);
    if (connection.has_length) value = value / connection.length.template Evaluate<T>(p);
    Matrix& target = connection.is_spring ? model.K : model.C;
    const int i = connection.first;
    const T a = connection.first_ratio.template Evaluate<T>(p);
    target(i, i) += value * a * a;
    if (connection.second >= 0) {
      const int j = connection.second;
      const T b = connection.second_ratio.template Evaluate<T>(p);
      target(j, j) += value * b * b;
      target(i, j) -= value * a * b;
      target(j, i) -= value * a * b;
    }
  }
  model.input_kind = input_kind_;
  model.b = Vector::Zero(n);
  model.b(input_.coordinate) = input_.ratio.template Evaluate<T>(p);
  if (input_kind_ == InputKind::kMotor) {
    model.resistance_ohm = input_.resistance.template Evaluate<T>(p);
    model.inductance_h = input_.inductance.template Evaluate<T>(p);
    model.back_emf_v_s_rad = input_.back_emf.template Evaluate<T>(p);
    model.torque_n_m_a = input_.torque_constant.template Evaluate<T>(p);
    model.amplifier_gain = input_.amplifier_gain.template Evaluate<T>(p);
  }
  const Eigen::Index num_out = static_cast<Eigen::Index>(outputs_.size());
  model.output_position = Matrix::Zero(num_out, n);
  model.output_velocity = Matrix::Zero(num_out, n);
  for (Eigen::Index k = 0; k < num_out; ++k) {
    const Output& output = outputs_[static_cast<std::size_t>(k)];
    Matrix& rows = output.quantity == OutputQuantity::kPosition ? model.output_position
                                                                : model.output_velocity;
    const T scale = output.scale.template Evaluate<T>(p);
    rows(k, output.coordinate) += scale;
    if (output.relative_to >= 0) rows(k, output.relative_to) -= scale;
    model.output_names.push_back(output.name);
    model.output_units.push_back(output.unit);
  }
  return model;
}

}  // namespace frlq
