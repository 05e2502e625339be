// A linear time-invariant system in state-space form.
//
//   continuous (sample_time_s == 0):  x' = A x + B u,       y = C x + D u
//   discrete   (sample_time_s  > 0):  x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]
//
// Shapes: A n×n, B n×m, C p×n, D p×m. Names are optional (empty vectors) but, when present,
// have one entry per state/input/output; they carry physical meaning ("slide_position_m").
// Units are the model's: SI throughout frlq (m, rad, s, V, A, N).
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace frlq {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  /// 0 for continuous time; otherwise the sample period in seconds.
  double sample_time_s = 0.0;
  std::vector<std::string> state_names;
  std::vector<std::string> input_names;
  std::vector<std::string> output_names;

  Eigen::Index num_states() const { return A.rows(); }
  Eigen::Index num_inputs() const { return B.cols(); }
  Eigen::Index num_outputs() const { return C.rows(); }
  bool is_discrete() const { return sample_time_s > 0.0; }

  /// Checks shapes, finiteness, name counts and sample time; on failure writes a message naming
  /// the field, its value or shape and the violated constraint into *error and returns false.
  bool IsValid(std::string* error) const;

  /// Index of the named output/input/state; throws std::out_of_range naming the missing name
  /// and listing the available ones.
  Eigen::Index OutputIndex(const std::string& name) const;
  Eigen::Index InputIndex(const std::string& name) const;
  Eigen::Index StateIndex(const std::string& name) const;

  /// The subsystem from the listed inputs to the listed outputs (same states).
  StateSpace Subsystem(const std::vector<Eigen::Index>& outputs,
                       const std::vector<Eigen::Index>& inputs) const;
};

/// Builds a StateSpace with D = 0 of the right shape and no names.
StateSpace MakeStateSpace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& C);
StateSpace MakeStateSpace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& C, const Eigen::MatrixXd& D);

/// Series connection: y = second(first(u)); first's outputs feed second's inputs.
StateSpace Series(const StateSpace& first, const StateSpace& second);

/// Eigenvalues of A (continuous poles, or discrete poles when is_discrete()).
Eigen::VectorXcd Poles(const StateSpace& system);

/// True when every pole has real part < -margin (continuous) or modulus < 1 - margin (discrete).
bool IsStable(const StateSpace& system, double margin = 0.0);

}  // namespace frlq
