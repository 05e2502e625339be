// Arithmetic expressions over named model parameters ("J_m + J_p / GR^2", "R / GR",
// "belt_axial_rigidity_N / (belt_half_length_m + stroke_offset_m)").
//
// Grammar (whitespace ignored):
//   expression := term (('+' | '-') term)*
//   term       := factor (('*' | '/') factor)*
//   factor     := ('-' factor) | primary ('^' integer)?
//   primary    := number | parameter_name | '(' expression ')'
// Exponents are integers (|e| <= 16) so that evaluation needs only +, -, *, / and works for any
// scalar type T with those operators (double, ceres::Jet). A plain YAML number is an expression
// too ("3.1").
//
// Parameters are resolved to indices into a parameter vector at parse time; evaluation is a
// template so that identification can differentiate the model with automatic differentiation.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/input_error.h"

namespace frlq {

class ParameterExpression {
 public:
  /// The constant 1 (the default transmission ratio, scale, ...).
  ParameterExpression();

  /// Parses `text`; parameter names are looked up in `parameter_names`.
  /// Throws InputError(file, key, text, ...) naming the unknown parameter or the syntax error.
  static ParameterExpression Parse(const std::string& text,
                                   const std::vector<std::string>& parameter_names,
                                   const std::string& file, const std::string& key, int line = -1);
  /// The constant `value`.
  static ParameterExpression Constant(double value);

  /// Value at the parameter vector p (p.size() must be at least the largest parameter index + 1;
  /// ContractError otherwise). Division by zero is not checked (IEEE / Jet semantics).
  template <typename T>
  T Evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& p) const;

  /// Indices of the parameters this expression refers to (sorted, unique).
  std::vector<Eigen::Index> ReferencedParameters() const;
  /// The source text ("1" for the default).
  const std::string& text() const { return text_; }

  enum class Operation {
    kConstant,
    kParameter,
    kAdd,
    kSubtract,
    kMultiply,
    kDivide,
    kNegate,
    kPower
  };
  struct Node {
    Operation operation = Operation::kConstant;
    double constant = 0.0;        ///< kConstant
    Eigen::Index parameter = -1;  ///< kParameter
    int exponent = 1;             ///< kPower
    int left = -1, right = -1;    ///< child node indices (right unused for kNegate, kPower)
  };

 private:
  template <typename T>
  T EvaluateNode(int node, const Eigen::Matrix<T, Eigen::Dynamic, 1>& p) const;

  std::vector<Node> nodes_;  // root is nodes_.back()
  std::string text_;
  friend class ExpressionParser;
};

// ---- implementation of the templates ----

template <typename T>
T ParameterExpression::Evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& p) const {
  Require(!nodes_.empty(), "ParameterExpression: empty expression");
  return EvaluateNode<T>(static_cast<int>(nodes_.size()) - 1, p);
}

template <typename T>
T ParameterExpression::EvaluateNode(int index, const Eigen::Matrix<T, Eigen::Dynamic, 1>& p) const {
  const Node& node = nodes_[static_cast<std::size_t>(index)];
  switch (node.operation) {
    case Operation::kConstant:
      return T(node.constant);
    case Operation::kParameter:
      Require(node.parameter < p.size(),
              "ParameterExpression '" + text_ + "': parameter vector too short");
      return p[node.parameter];
    case Operation::kAdd:
      return EvaluateNode<T>(node.left, p) + EvaluateNode<T>(node.right, p);
    case Operation::kSubtract:
      return EvaluateNode<T>(node.left, p) - EvaluateNode<T>(node.right, p);
    case Operation::kMultiply:
      return EvaluateNode<T>(node.left, p) * EvaluateNode<T>(node.right, p);
    case Operation::kDivide:
      return EvaluateNode<T>(node.left, p) / EvaluateNode<T>(node.right, p);
    case Operation::kNegate:
      return -EvaluateNode<T>(node.left, p);
    case Operation::kPower: {
      const T base = EvaluateNode<T>(node.left, p);
      T result(1.0);
      const int count = node.exponent < 0 ? -node.exponent : node.exponent;
      for (int k = 0; k < count; ++k) result = result * base;
      return node.exponent < 0 ? T(1.0) / result : result;
    }
  }
  throw ContractError("ParameterExpression: unknown operation");
}

}  // namespace frlq
