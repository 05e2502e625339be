// Frequency response of a single-input system in real block-diagonal coordinates, O(n) per
// frequency: the fast exact evaluator behind margin refinement (many frequencies per design
// on a fixed plant).
//
//   A = V T V^{-1},  T = blockdiag(T_1, ..., T_k)  (real; T_j quasi-upper-triangular),
//   C (sI - A)^{-1} b = sum_j (C V)_j (sI - T_j)^{-1} (V^{-1} b)_j.
//
// Construction: real Schur form A = U T U' (orthogonal U), then the diagonal blocks of T are
// decoupled greedily from the top by Sylvester equations T11 X - X T22 = -T12 (Bavely &
// Stewart 1979, as in MATLAB's bdschur). A cluster whose coupling X would exceed
// max_coupling (an ill-conditioned split: nearly equal or defective eigenvalues, e.g. the double
// pole of a rigid body without friction) grows by the next diagonal block instead, so the
// transformation V stays well conditioned (cond(V) bounded by the product of (1 + ||X||)) and a
// defective eigenvalue simply stays inside a block. Blocks of size 1 and 2 are evaluated in
// closed form, larger clusters by a small complex solve.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <complex>
#include <vector>

namespace frlq {

struct BlockDiagonalResponseOptions {
  /// Largest max-norm of a Sylvester coupling X accepted when splitting off a cluster. > 1.
  /// Default 1e4: each accepted split costs at most ~4 digits in the worst case, and splits of
  /// well-separated modes have ||X|| of order 1.
  double max_coupling = 1e4;
};

class BlockDiagonalFrequencyResponse {
 public:
  /// A n × n (n >= 0), b n, C p × n (p >= 1). sample_time_s > 0: discrete system evaluated at
  /// z = e^{jωT}; 0: continuous at s = jω. Throws ContractError on inconsistent sizes or
  /// non-finite entries. If the block form fails its reconstruction check, one dense block (the
  /// Schur form itself, orthogonal, always exact) is used.
  BlockDiagonalFrequencyResponse(const Eigen::Ref<const Eigen::MatrixXd>& A,
                         const Eigen::Ref<const Eigen::VectorXd>& b,
                         const Eigen::Ref<const Eigen::MatrixXd>& C, double sample_time_s,
                         const BlockDiagonalResponseOptions& options = {});
  BlockDiagonalFrequencyResponse() = default;

  /// Output `output` at angular frequency omega_rad_s. Non-finite at an exact pole.
  std::complex<double> Evaluate(double omega_rad_s, Eigen::Index output) const;
  /// At an arbitrary complex point s (or z for a discrete system).
  std::complex<double> EvaluateAt(std::complex<double> point, Eigen::Index output) const;
  /// Two outputs at one frequency for about the cost of one Evaluate: the resolvent
  /// (sI - T_j)^{-1} b_j of each block is shared by both (the margin refinement's loop gain
  /// needs the position and velocity responses at every frequency it probes).
  std::array<std::complex<double>, 2> EvaluatePair(double omega_rad_s, Eigen::Index first_output,
                                                   Eigen::Index second_output) const;
  /// EvaluatePair at an arbitrary complex point s (or z for a discrete system).
  std::array<std::complex<double>, 2> EvaluatePairAt(std::complex<double> point,
                                                     Eigen::Index first_output,
                                                     Eigen::Index second_output) const;
  /// EvaluatePairAt with the first and second derivatives with respect to the point (d/ds, or
  /// d/dz for a discrete system): [output][0, 1, 2] = value, first, second derivative. One
  /// reciprocal per block (for a 2 × 2 block the output is N/D with N linear and D quadratic in
  /// the point, differentiated in closed form), for about twice the cost of EvaluatePairAt: the
  /// Newton steps of the margins' peak refinement.
  std::array<std::array<std::complex<double>, 3>, 2> EvaluatePairWithDerivativesAt(
      std::complex<double> point, Eigen::Index first_output, Eigen::Index second_output) const;
  /// 0 for a continuous system, else the sample time T of z = e^{jωT}.
  double sample_time_s() const { return sample_time_s_; }

  /// Sizes of the diagonal blocks (sum = n).
  const std::vector<int>& block_sizes() const { return block_size_; }
  /// Eigenvalues of A (from the Schur form), in block order.
  const Eigen::VectorXcd& eigenvalues() const { return eigenvalues_; }
  /// Upper bound on the condition number of V used by the coupling guard.
  double condition_bound() const { return condition_bound_; }

 private:
  double sample_time_s_ = 0.0;
  std::vector<int> block_size_, block_offset_;
  Eigen::MatrixXd T_;    // block diagonal
  Eigen::VectorXd b_;    // V^{-1} b
  Eigen::MatrixXd C_;    // C V
  // For a 2 × 2 block at offset o and output i: c'adj(sI - T_j) b_j = α q + β p + γ with
  // p = s - T(o,o), q = s - T(o+1,o+1); (α, β, γ) = numerator_(3i .. 3i+2, o).
  Eigen::MatrixXd numerator_;
  Eigen::VectorXcd eigenvalues_;
  double condition_bound_ = 1.0;
};

}  // namespace frlq
