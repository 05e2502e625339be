#include "model/parameter_expression.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace frlq {

// Recursive-descent parser for the grammar in the header. Errors become InputError naming the
// file, the key holding the expression, the text and what went wrong at which character.
class ExpressionParser {
 public:
  ExpressionParser(const std::string& text, const std::vector<std::string>& names,
                   const std::string& file, const std::string& key, int line)
      : text_(text), names_(names), file_(file), key_(key), line_(line) {}

  ParameterExpression Parse() {
    result_.text_ = text_;
    result_.nodes_.clear();
    SkipSpace();
    if (position_ >= text_.size()) Fail("a non-empty expression");
    ParseExpression();
    SkipSpace();
    if (position_ != text_.size()) {
      Fail("an operator (+ - * / ^) or the end of the expression at character " +
           std::to_string(position_ + 1));
    }
    return std::move(result_);
  }

 private:
  using Node = ParameterExpression::Node;
  using Operation = ParameterExpression::Operation;

  [[noreturn]] void Fail(const std::string& expected) const {
    throw InputError(file_, key_, text_, expected, line_);
  }
  void SkipSpace() {
    while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_])))
      ++position_;
  }
  bool Peek(char c) {
    SkipSpace();
    return position_ < text_.size() && text_[position_] == c;
  }
  int Add(Node node) {
    result_.nodes_.push_back(node);
    return static_cast<int>(result_.nodes_.size()) - 1;
  }
  int Binary(Operation operation, int left, int right) {
    Node node;
    node.operation = operation;
    node.left = left;
    node.right = right;
    return Add(node);
  }

  int ParseExpression() {
    int left = ParseTerm();
    while (true) {
      if (Peek('+')) {
        ++position_;
        left = Binary(Operation::kAdd, left, ParseTerm());
      } else if (Peek('-')) {
        ++position_;
        left = Binary(Operation::kSubtract, left, ParseTerm());
      } else {
        return left;
      }
    }
  }
  int ParseTerm() {
    int left = ParseFactor();
    while (true) {
      if (Peek('*')) {
        ++position_;
        left = Binary(Operation::kMultiply, left, ParseFactor());
      } else if (Peek('/')) {
        ++position_;
        left = Binary(Operation::kDivide, left, ParseFactor());
      } else {
        return left;
      }
    }
  }
  int ParseFactor() {
    if (Peek('-')) {
      ++position_;
      Node node;
      node.operation = Operation::kNegate;
      node.left = ParseFactor();
      return Add(node);
    }
    if (Peek('+')) {
      ++position_;
      return ParseFactor();
    }
    const int base = ParsePrimary();
    if (!Peek('^')) return base;
    ++position_;
    SkipSpace();
    const std::size_t start = position_;
    if (position_ < text_.size() && (text_[position_] == '-' || text_[position_] == '+'))
      ++position_;
    while (position_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[position_])))
      ++position_;
    const std::string digits = text_.substr(start, position_ - start);
    if (digits.empty() || digits == "-" || digits == "+") {
      Fail("an integer exponent after '^' at character " + std::to_string(start + 1));
    }
    const int exponent = std::atoi(digits.c_str());
    if (std::abs(exponent) > 16) Fail("an integer exponent with |exponent| <= 16");
    Node node;
    node.operation = Operation::kPower;
    node.left = base;
    node.exponent = exponent;
    return Add(node);
  }
  int ParsePrimary() {
    SkipSpace();
    if (position_ >= text_.size()) Fail("a number, parameter name or '(' at the end");
    const char c = text_[position_];
    if (c == '(') {
      ++position_;
      const int inner = ParseExpression();
      if (!Peek(')')) Fail("a closing ')' at character " + std::to_string(position_ + 1));
      ++position_;
      return inner;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* begin = text_.c_str() + position_;
      char* end = nullptr;
      const double value = std::strtod(begin, &end);
      if (end == begin || !std::isfinite(value))
        Fail("a number at character " + std::to_string(position_ + 1));
      position_ += static_cast<std::size_t>(end - begin);
      Node node;
      node.operation = Operation::kConstant;
      node.constant = value;
      return Add(node);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = position_;
      while (
          position_ < text_.size() &&
          (std::isalnum(static_cast<unsigned char>(text_[position_])) || text_[position_] == '_'))
        ++position_;
      const std::string name = text_.substr(start, position_ - start);
      const auto it = std::find(names_.begin(), names_.end(), name);
      if (it == names_.end()) {
        throw InputError(
            file_, key_, text_,
            "a known parameter (unknown parameter '" + name + "'; declare it under 'parameters:')",
            line_);
      }
      Node node;
      node.operation = Operation::kParameter;
      node.parameter = static_cast<Eigen::Index>(it - names_.begin());
      return Add(node);
    }
    Fail("a number, parameter name or '(' at character " + std::to_string(position_ + 1));
  }

  const std::string& text_;
  const std::vector<std::string>& names_;
  const std::string& file_;
  const std::string& key_;
  int line_;
  std::size_t position_ = 0;
  ParameterExpression result_;
};

ParameterExpression::ParameterExpression() {
  Node node;
  node.operation = Operation::kConstant;
  node.constant = 1.0;
  nodes_.push_back(node);
  text_ = "1";
}

ParameterExpression ParameterExpression::Constant(double value) {
  ParameterExpression expression;
  expression.nodes_[0].constant = value;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  expression.text_ = buffer;
  return expression;
}

ParameterExpression ParameterExpression::Parse(const std::string& text,
                                               const std::vector<std::string>& parameter_names,
                                               const std::string& file, const std::string& key,
                                               int line) {
  ExpressionParser parser(text, parameter_names, file, key, line);
  ParameterExpression parsed = parser.Parse();
  return parsed;
}

std::vector<Eigen::Index> ParameterExpression::ReferencedParameters() const {
  std::vector<Eigen::Index> indices;
  for (const Node& node : nodes_) {
    if (node.operation == Operation::kParameter) indices.push_back(node.parameter);
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

}  // namespace frlq
