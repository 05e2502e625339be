// Frequency response of a one-input one-output linear system, and its derivatives, from one
// eigendecomposition of the system matrix.
//
// For x' = A x + B u, y = C x with A = V diag(lambda) V^-1 (diagonalisable), the response at
// s = j omega is
//     H(s) = sum_i (C V)_i (V^-1 B)_i / (s - lambda_i),
// O(n) per frequency after one O(n^3) decomposition, instead of one O(n^3) solve per frequency.
// Derivatives with respect to a direction k in which A, B, C change by dA_k, dB_k, dC_k follow
// from d(sI - A)^-1 = (sI - A)^-1 dA (sI - A)^-1:
//     dH_k = dC_k R B + C R dA_k R B + C R dB_k,   R = V diag(1/(s - lambda)) V^-1,
// O(n^2) per frequency and direction with W dA_k V precomputed (W = V^-1).
//
// Valid only when V is well conditioned: `valid()` is false when cond(V) (Frobenius norms of V
// and V^-1) exceeds `maximum_condition`, e.g. for a defective A (a Jordan block); callers then
// fall back to a solve per frequency. Frequencies in rad/s; shapes: A n x n, B n, C 1 x n,
// each dA_k / dB_k / dC_k the same shape (all three lists the same length, possibly empty).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace frlq {

struct LinearSensitivityModel {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  std::vector<Eigen::MatrixXd> dA;  ///< one per derivative direction
  std::vector<Eigen::VectorXd> dB;
  std::vector<Eigen::RowVectorXd> dC;
};

class ModalFrequencyResponse {
 public:
  /// Decomposes A (Eigen::EigenSolver). 1e8 keeps the rounding amplification of the modal sum
  /// (~cond(V) * 1e-16) below 1e-8 relative, the agreement the unit test demands against the
  /// per-frequency solve. Throws ContractError on inconsistent shapes.
  explicit ModalFrequencyResponse(const LinearSensitivityModel& model,
                                  double maximum_condition = 1e8);

  bool valid() const { return valid_; }
  double condition() const { return condition_; }
  int num_directions() const { return static_cast<int>(modal_dA_.size()); }

  /// H(j omega_k). Requires valid().
  std::vector<std::complex<double>> Response(const std::vector<double>& omega_rad_s) const;

  /// Whether the modal sum is accurate at omega: the partial fractions of a response of high
  /// relative degree cancel far above the modes (terms ~1/s, sum ~1/s^k), losing
  /// cond(V) * sum|terms| / |sum| * 1e-16 of relative accuracy; the sum is trusted while that
  /// stays below 1e-10 (callers evaluate the other frequencies directly).
  std::vector<bool> Accurate(const std::vector<double>& omega_rad_s) const;

  struct ResponseWithDerivatives {
    std::vector<std::complex<double>> value;                    ///< per frequency
    std::vector<std::vector<std::complex<double>>> derivative;  ///< [frequency][direction]
  };
  /// H(j omega_k) and dH/d direction. Requires valid().
  ResponseWithDerivatives ResponseAndDerivatives(const std::vector<double>& omega_rad_s) const;

 private:
  bool valid_ = false;
  double condition_ = 0.0;
  Eigen::VectorXcd lambda_;
  Eigen::RowVectorXcd c_modal_;  // C V
  Eigen::VectorXcd b_modal_;     // V^-1 B
  std::vector<Eigen::MatrixXcd> modal_dA_;    // V^-1 dA_k V
  std::vector<Eigen::VectorXcd> modal_dB_;    // V^-1 dB_k
  std::vector<Eigen::RowVectorXcd> modal_dC_;  // dC_k V
};

}  // namespace frlq
