#include "linear/frequency_response.h"

#include <cmath>
#include <numbers>

#include "core/input_error.h"
#include "linear/balancing.h"

namespace frlq {
namespace {

using Complex = std::complex<double>;

// Solves (s I - H) X = R in place for X (R is overwritten), H upper Hessenberg, in O(n^2 m).
// Gaussian elimination with partial pivoting: in column k only rows k and k+1 are nonzero at or
// below the diagonal, so each step compares two candidates, optionally swaps the two rows (the
// row-k+1 fill stays within the upper Hessenberg band), and eliminates one entry. The result is
// upper triangular U; back substitution gives X. `work` must be n x n; it receives s I - H.
// At an exact pole (a zero pivot) the solution contains infinities, which is the mathematically
// right answer for the response at a pole and is reported, not hidden.
void SolveShiftedHessenberg(const Eigen::MatrixXcd& H, Complex s, Eigen::MatrixXcd& work,
                            Eigen::MatrixXcd& R) {
  const Eigen::Index n = H.rows();
  const Eigen::Index m = R.cols();
  work.noalias() = -H;
  work.diagonal().array() += s;
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (std::abs(work(k + 1, k)) > std::abs(work(k, k))) {
      for (Eigen::Index j = k; j < n; ++j) std::swap(work(k, j), work(k + 1, j));
      for (Eigen::Index j = 0; j < m; ++j) std::swap(R(k, j), R(k + 1, j));
    }
    const Complex pivot = work(k, k);
    if (pivot == Complex(0.0, 0.0)) continue;  // column already zero below the diagonal
    const Complex l = work(k + 1, k) / pivot;
    if (l == Complex(0.0, 0.0)) continue;
    work(k + 1, k) = 0.0;
    for (Eigen::Index j = k + 1; j < n; ++j) work(k + 1, j) -= l * work(k, j);
    for (Eigen::Index j = 0; j < m; ++j) R(k + 1, j) -= l * R(k, j);
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      Complex sum = R(i, j);
      for (Eigen::Index c = i + 1; c < n; ++c) sum -= work(i, c) * R(c, j);
      R(i, j) = sum / work(i, i);
    }
  }
}

Complex FrequencyVariable(double omega_rad_s, double sample_time_s) {
  if (sample_time_s > 0.0) return std::polar(1.0, omega_rad_s * sample_time_s);
  return Complex(0.0, omega_rad_s);
}

}  // namespace

// Derivation: with D_b the balancing scaling (A = D_b A_b D_b^{-1}) and Q orthogonal with
// A_b = Q H Q^T, (sI - A)^{-1} = D_b Q (sI - H)^{-1} Q^T D_b^{-1}, so
//   G(s) = (C D_b Q) (sI - H)^{-1} (Q^T D_b^{-1} B) + D.
// Balancing first makes the Householder reduction's backward error (proportional to ||A_b||)
// small relative to every entry of the stiff model; the per-frequency solve is then backward
// stable for the Hessenberg matrix with partial pivoting.
FrequencyResponseEvaluator::FrequencyResponseEvaluator(const StateSpace& system) {
  std::string error;
  Require(system.IsValid(&error), "FrequencyResponseEvaluator: invalid system: " + error);
  sample_time_s_ = system.sample_time_s;
  D_ = system.D.cast<Complex>();
  const Eigen::Index n = system.num_states();
  if (n == 0) {
    H_.resize(0, 0);
    QtB_.resize(0, system.num_inputs());
    CQ_.resize(system.num_outputs(), 0);
    return;
  }
  const BalancedMatrix balanced = BalanceMatrix(system.A);
  const Eigen::MatrixXd Bb = balanced.scaling.cwiseInverse().asDiagonal() * system.B;
  const Eigen::MatrixXd Cb = system.C * balanced.scaling.asDiagonal();
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg(balanced.balanced);
  const Eigen::MatrixXd Q = hessenberg.matrixQ();
  Eigen::MatrixXd H = hessenberg.matrixH();
  // matrixH() returns exact zeros below the subdiagonal; make sure (the solver relies on it).
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 2; i < n; ++i) H(i, j) = 0.0;
  }
  H_ = H.cast<Complex>();
  QtB_ = (Q.transpose() * Bb).cast<Complex>();
  CQ_ = (Cb * Q).cast<Complex>();
}

Eigen::MatrixXcd FrequencyResponseEvaluator::Evaluate(double omega_rad_s) const {
  Require(std::isfinite(omega_rad_s), "FrequencyResponseEvaluator::Evaluate: omega not finite");
  const Eigen::Index n = H_.rows();
  if (n == 0) return D_;
  Eigen::MatrixXcd work(n, n);
  Eigen::MatrixXcd X = QtB_;
  SolveShiftedHessenberg(H_, FrequencyVariable(omega_rad_s, sample_time_s_), work, X);
  Eigen::MatrixXcd G = D_;
  G.noalias() += CQ_ * X;
  return G;
}

Eigen::VectorXcd FrequencyResponseEvaluator::Evaluate(
    const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s, Eigen::Index output,
    Eigen::Index input) const {
  Require(output >= 0 && output < D_.rows(), "FrequencyResponseEvaluator::Evaluate: output index " +
                                                 std::to_string(output) + " outside [0, " +
                                                 std::to_string(D_.rows()) + ")");
  Require(input >= 0 && input < D_.cols(), "FrequencyResponseEvaluator::Evaluate: input index " +
                                               std::to_string(input) + " outside [0, " +
                                               std::to_string(D_.cols()) + ")");
  Require(omega_rad_s.allFinite(), "FrequencyResponseEvaluator::Evaluate: omega not finite");
  const Eigen::Index n = H_.rows();
  Eigen::VectorXcd response(omega_rad_s.size());
  if (n == 0) {
    response.setConstant(D_(output, input));
    return response;
  }
  // Workspaces allocated once for all frequencies.
  Eigen::MatrixXcd work(n, n);
  Eigen::MatrixXcd x(n, 1);
  for (Eigen::Index k = 0; k < omega_rad_s.size(); ++k) {
    x = QtB_.col(input);
    SolveShiftedHessenberg(H_, FrequencyVariable(omega_rad_s(k), sample_time_s_), work, x);
    response(k) = CQ_.row(output).transpose().cwiseProduct(x.col(0)).sum() + D_(output, input);
  }
  return response;
}

Eigen::VectorXcd FrequencyResponse(const StateSpace& system,
                                   const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                   Eigen::Index output, Eigen::Index input) {
  return FrequencyResponseEvaluator(system).Evaluate(omega_rad_s, output, input);
}

Eigen::VectorXd LogSpace(double lo, double hi, int n) {
  Require(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && hi > 0.0,
          "LogSpace: lo and hi must be finite and positive, got lo = " + std::to_string(lo) +
              ", hi = " + std::to_string(hi));
  Require(n >= 1, "LogSpace: n must be >= 1, got " + std::to_string(n));
  Eigen::VectorXd values(n);
  if (n == 1) {
    values(0) = lo;
    return values;
  }
  const double log_lo = std::log10(lo), log_hi = std::log10(hi);
  for (int i = 0; i < n; ++i) {
    values(i) = std::pow(10.0, log_lo + (log_hi - log_lo) * i / (n - 1));
  }
  values(0) = lo;  // exact endpoints, independent of rounding in pow/log10
  values(n - 1) = hi;
  return values;
}

BodeData Bode(const StateSpace& system, const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
              Eigen::Index output, Eigen::Index input) {
  const Eigen::VectorXcd response = FrequencyResponse(system, omega_rad_s, output, input);
  BodeData bode;
  bode.omega_rad_s = omega_rad_s;
  bode.magnitude_db.resize(response.size());
  bode.phase_deg.resize(response.size());
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double previous = 0.0;
  for (Eigen::Index k = 0; k < response.size(); ++k) {
    bode.magnitude_db(k) = 20.0 * std::log10(std::abs(response(k)));
    double phase = std::arg(response(k));
    if (k > 0) {
      // Unwrap: add the multiple of 2 pi that brings the jump from the previous sample into
      // [-pi, pi).
      phase -= kTwoPi * std::floor((phase - previous + std::numbers::pi) / kTwoPi);
    }
    previous = phase;
    bode.phase_deg(k) = phase * 180.0 / std::numbers::pi;
  }
  return bode;
}

}  // namespace frlq
