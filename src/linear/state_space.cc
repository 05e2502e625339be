#include "linear/state_space.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/input_error.h"
#include "linear/balancing.h"

namespace frlq {
namespace {

std::string ShapeText(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

Eigen::Index FindName(const std::vector<std::string>& names, const std::string& name,
                      const char* kind) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<Eigen::Index>(i);
  }
  std::ostringstream message;
  message << "no " << kind << " named '" << name << "'; available " << kind << "s: ";
  if (names.empty()) {
    message << "(none: the system has no " << kind << " names)";
  } else {
    for (std::size_t i = 0; i < names.size(); ++i) {
      message << (i == 0 ? "" : ", ") << "'" << names[i] << "'";
    }
  }
  throw std::out_of_range(message.str());
}

bool CheckNames(const std::vector<std::string>& names, Eigen::Index expected, const char* field,
                std::string* error) {
  if (!names.empty() && static_cast<Eigen::Index>(names.size()) != expected) {
    return Fail(error, std::string(field) + " has " + std::to_string(names.size()) +
                           " entries; expected 0 (unnamed) or " + std::to_string(expected));
  }
  return true;
}

}  // namespace

bool StateSpace::IsValid(std::string* error) const {
  const Eigen::Index n = A.rows();
  if (A.cols() != n) return Fail(error, "A is " + ShapeText(A) + "; expected a square matrix");
  if (B.rows() != n) {
    return Fail(error, "B is " + ShapeText(B) + "; expected " + std::to_string(n) +
                           " rows (the number of states, rows of A)");
  }
  if (C.cols() != n) {
    return Fail(error, "C is " + ShapeText(C) + "; expected " + std::to_string(n) +
                           " columns (the number of states, rows of A)");
  }
  if (D.rows() != C.rows() || D.cols() != B.cols()) {
    return Fail(error, "D is " + ShapeText(D) + "; expected " + std::to_string(C.rows()) + "x" +
                           std::to_string(B.cols()) + " (outputs x inputs)");
  }
  if (!A.allFinite()) return Fail(error, "A has non-finite entries; expected all finite");
  if (!B.allFinite()) return Fail(error, "B has non-finite entries; expected all finite");
  if (!C.allFinite()) return Fail(error, "C has non-finite entries; expected all finite");
  if (!D.allFinite()) return Fail(error, "D has non-finite entries; expected all finite");
  if (!std::isfinite(sample_time_s) || sample_time_s < 0.0) {
    std::ostringstream message;
    message << "sample_time_s = " << sample_time_s
            << "; expected 0 (continuous) or a finite positive period in seconds";
    return Fail(error, message.str());
  }
  if (!CheckNames(state_names, n, "state_names", error)) return false;
  if (!CheckNames(input_names, B.cols(), "input_names", error)) return false;
  if (!CheckNames(output_names, C.rows(), "output_names", error)) return false;
  return true;
}

Eigen::Index StateSpace::OutputIndex(const std::string& name) const {
  return FindName(output_names, name, "output");
}
Eigen::Index StateSpace::InputIndex(const std::string& name) const {
  return FindName(input_names, name, "input");
}
Eigen::Index StateSpace::StateIndex(const std::string& name) const {
  return FindName(state_names, name, "state");
}

StateSpace StateSpace::Subsystem(const std::vector<Eigen::Index>& outputs,
                                 const std::vector<Eigen::Index>& inputs) const {
  for (Eigen::Index o : outputs) {
    if (!(o >= 0 && o < num_outputs())) {
      throw ContractError("Subsystem: output index " + std::to_string(o) + " outside [0, " +
                          std::to_string(num_outputs()) + ")");
    }
  }
  for (Eigen::Index i : inputs) {
    if (!(i >= 0 && i < num_inputs())) {
      throw ContractError("Subsystem: input index " + std::to_string(i) + " outside [0, " +
                          std::to_string(num_inputs()) + ")");
    }
  }
  StateSpace sub;
  sub.A = A;
  sub.sample_time_s = sample_time_s;
  sub.state_names = state_names;
  const auto p = static_cast<Eigen::Index>(outputs.size());
  const auto m = static_cast<Eigen::Index>(inputs.size());
  sub.B.resize(num_states(), m);
  sub.C.resize(p, num_states());
  sub.D.resize(p, m);
  for (Eigen::Index j = 0; j < m; ++j) sub.B.col(j) = B.col(inputs[j]);
  for (Eigen::Index k = 0; k < p; ++k) {
    sub.C.row(k) = C.row(outputs[k]);
    for (Eigen::Index j = 0; j < m; ++j) sub.D(k, j) = D(outputs[k], inputs[j]);
  }
  if (!input_names.empty()) {
    for (Eigen::Index i : inputs) sub.input_names.push_back(input_names[i]);
  }
  if (!output_names.empty()) {
    for (Eigen::Index o : outputs) sub.output_names.push_back(output_names[o]);
  }
  return sub;
}

StateSpace MakeStateSpace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& C) {
  return MakeStateSpace(A, B, C, Eigen::MatrixXd::Zero(C.rows(), B.cols()));
}

StateSpace MakeStateSpace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& C, const Eigen::MatrixXd& D) {
  StateSpace system;
  system.A = A;
  system.B = B;
  system.C = C;
  system.D = D;
  std::string error;
  if (!system.IsValid(&error)) {
    throw ContractError("MakeStateSpace: " + error);
  }
  return system;
}

// x = [x1; x2], u1 = u, u2 = y1 = C1 x1 + D1 u:
//   x1' = A1 x1 + B1 u
//   x2' = A2 x2 + B2 C1 x1 + B2 D1 u
//   y   = C2 x2 + D2 C1 x1 + D2 D1 u
StateSpace Series(const StateSpace& first, const StateSpace& second) {
  std::string error;
  if (!first.IsValid(&error)) {
    throw ContractError("Series: first system invalid: " + error);
  }
  if (!second.IsValid(&error)) {
    throw ContractError("Series: second system invalid: " + error);
  }
  if (!(first.num_outputs() == second.num_inputs())) {
    throw ContractError("Series: first has " + std::to_string(first.num_outputs()) +
                        " outputs but second has " + std::to_string(second.num_inputs()) +
                        " inputs");
  }
  if (!(first.sample_time_s == second.sample_time_s)) {
    throw ContractError("Series: sample times differ (" + std::to_string(first.sample_time_s) +
                        " vs " + std::to_string(second.sample_time_s) + ")");
  }
  const Eigen::Index n1 = first.num_states(), n2 = second.num_states();
  StateSpace s;
  s.sample_time_s = first.sample_time_s;
  s.A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  s.A.topLeftCorner(n1, n1) = first.A;
  s.A.bottomLeftCorner(n2, n1) = second.B * first.C;
  s.A.bottomRightCorner(n2, n2) = second.A;
  s.B.resize(n1 + n2, first.num_inputs());
  s.B.topRows(n1) = first.B;
  s.B.bottomRows(n2) = second.B * first.D;
  s.C.resize(second.num_outputs(), n1 + n2);
  s.C.leftCols(n1) = second.D * first.C;
  s.C.rightCols(n2) = second.C;
  s.D = second.D * first.D;
  // State names are kept only when both parts name their states (or have none), so that the
  // name count always matches.
  const bool first_named = n1 == 0 || !first.state_names.empty();
  const bool second_named = n2 == 0 || !second.state_names.empty();
  if (first_named && second_named && n1 + n2 > 0) {
    s.state_names = first.state_names;
    s.state_names.insert(s.state_names.end(), second.state_names.begin(), second.state_names.end());
  }
  s.input_names = first.input_names;
  s.output_names = second.output_names;
  return s;
}

// Eigenvalues are computed from the balanced A (an exact similarity by powers of 2): the QR
// algorithm's error is proportional to ||A||, and balancing can reduce that by many orders of
// magnitude for stiff mechanical models.
Eigen::VectorXcd Poles(const StateSpace& system) {
  if (!(system.A.rows() == system.A.cols())) {
    throw ContractError("Poles: A must be square, got " + ShapeText(system.A));
  }
  if (system.A.rows() == 0) return Eigen::VectorXcd();
  const BalancedMatrix balanced = BalanceMatrix(system.A);
  Eigen::EigenSolver<Eigen::MatrixXd> solver(balanced.balanced, /*computeEigenvectors=*/false);
  if (!(solver.info() == Eigen::Success)) {
    throw ContractError("Poles: eigenvalue iteration did not converge");
  }
  return solver.eigenvalues();
}

bool IsStable(const StateSpace& system, double margin) {
  const Eigen::VectorXcd poles = Poles(system);
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    if (system.is_discrete()) {
      if (!(std::abs(poles(i)) < 1.0 - margin)) return false;
    } else {
      if (!(poles(i).real() < -margin)) return false;
    }
  }
  return true;
}

}  // namespace frlq
